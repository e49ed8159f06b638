"""Making the label set a config trains on, on first use, before the
Runner starts.

A config says how to make the training dataset's ``label_file``::

    label_set = dict(
        generator=dict(type='IPMLabeler', mode='elevation'),
        on_mismatch='error')  # or 'regenerate'
    train_dataloader = dict(dataset=dict(label_file='data/...json', ...))

``tools/train.py`` calls :func:`prepare_label_set` before it builds the
Runner: if the file is missing, the generator labels the training split's
2D labels (the processes of a distributed run share the scenes, and a
single process shares them with ``scene_workers`` forked ones; see
:func:`projects.maprf.label_generators.write_label_set`); if it exists, it
must record this generator and its settings (else an error naming the
difference, or a new set where ``on_mismatch='regenerate'``). The training
dataset then checks the same provenance when it loads the set.
"""
import copy
import os.path as osp

from mmengine.config import Config
from mmengine.logging import print_log

from ..label_generators import write_label_set
from ..registry import DATASETS, LABEL_GENERATORS
from ..structures import load_map_json, provenance_mismatches
from ..utils import ThreadGovernor, process_rank, scene_workers

__all__ = ['prepare_label_set']

_MODES = ('error', 'regenerate')


def prepare_label_set(cfg: Config) -> None:
    """Makes (or checks) the training dataset's ``label_file`` with the
    generator of ``cfg.label_set``, and makes that dataset check it on
    load. Does nothing for a config without ``label_set``.

    Args:
        cfg (Config): a training config (``label_set``,
            ``train_dataloader.dataset``); ``train_dataloader.dataset``
            gets ``label_expect`` (the label set's name and the
            generator's settings) unless it sets its own.

    Raises:
        ValueError: a bad ``label_set`` entry, or an existing set made
            otherwise (``on_mismatch='error'``).
    """
    spec = cfg.get('label_set')
    if not spec:
        return
    unknown = set(spec) - {'generator', 'on_mismatch'}
    if unknown or 'generator' not in spec:
        raise ValueError(f'label_set needs a generator (and may set '
                         f'on_mismatch), got {dict(spec)}')
    mode = spec.get('on_mismatch', 'error')
    if mode not in _MODES:
        raise ValueError(f'label_set.on_mismatch must be one of {_MODES}, '
                         f'got {mode!r}')
    dataset_cfg = cfg.train_dataloader.dataset
    out = dataset_cfg.get('label_file')
    if not out:
        raise ValueError('label_set makes the training dataset\'s '
                         'label_file, but train_dataloader.dataset has none')
    generator = LABEL_GENERATORS.build(copy.deepcopy(spec['generator']))
    expect = dict(label_set=generator.label_set,
                  generator=generator.settings())
    if dataset_cfg.get('label_expect') is None:
        dataset_cfg.label_expect = expect
    if osp.exists(out):
        problems = provenance_mismatches(load_map_json(out).meta, expect)
        if not problems:
            return
        if mode == 'error':
            raise ValueError(
                f'{out} was made otherwise than label_set asks: '
                + '; '.join(problems) + ". Delete it, or set "
                "label_set.on_mismatch='regenerate'")
        print_log(f'{out} was made otherwise ({"; ".join(problems)}): '
                  'making it again', logger='current')
    frames = DATASETS.build(
        dict(copy.deepcopy(dataset_cfg), label_file=None, label_expect=None,
             pipeline=[], load_images=False, load_labels2d=True,
             test_mode=False))
    rank, world_size = process_rank()
    workers = scene_workers(cfg.get('scene_workers'))
    print_log(f'Making the label set {out} with {spec["generator"]} '
              f'(first use; {max(world_size, workers)} process(es))',
              logger='current')
    write_label_set(generator, frames, out, frames.split,
                    progress=rank == 0, rank=rank, world_size=world_size,
                    governor=ThreadGovernor(), workers=workers)
