"""Writing a generator's label set for a dataset split: atomic, with
provenance, resumable scene by scene."""
import json
import os
import os.path as osp
import re
import shutil
import time

from ..structures import MapJSONSample, dump_map_json, load_map_json
from ..utils import dump_json_atomic

__all__ = ['write_label_set']


def _source_meta(root):
    path = osp.join(root, 'meta.json')
    if not osp.isfile(path):
        return None
    with open(path, encoding='utf-8') as f:
        meta = json.load(f)
    return {k: meta[k] for k in ('generator', 'source', 'seed', 'scenes',
                                 'logs') if k in meta}


def _open_partial(path, run):
    """The scenes an earlier run with the same settings finished
    (scene -> {token: MapJSONSample}), kept under ``path``."""
    settings_file = osp.join(path, 'run.json')
    if not osp.isdir(path):
        os.makedirs(path)
        dump_json_atomic(run, settings_file)
        return {}
    with open(settings_file, encoding='utf-8') as f:
        earlier = json.load(f)
    if earlier != run:
        raise ValueError(f'{path} holds an unfinished run with other '
                         f'settings ({earlier}); delete it to start over')
    done = {}
    for name in sorted(os.listdir(path)):
        if name.endswith('.scene.json'):
            scene = load_map_json(osp.join(path, name))
            done[scene.meta['scene']] = scene.samples
    return done


def write_label_set(generator, dataset, out: str, split: str,
                    progress: bool = True) -> dict:
    """Labels every frame of a dataset and writes the label set (map JSON,
    no scores) atomically.

    ``meta`` records the label set's name, the generator's settings, the
    data root, the split and the data root's own provenance. Finished
    scenes are kept in ``OUT.partial/`` until the end, so an interrupted
    run resumes where it stopped; a run with other settings is refused.

    Args:
        generator: a label generator with ``label_set`` (its name),
            ``settings()`` and ``label_scenes(dataset, skip, progress)``
            (e.g. :class:`IPMLabeler`).
        dataset (BaseMapDataset): the frames (with 2D labels).
        out (str): the label set to write.
        split (str): the split's name, for provenance.
        progress (bool): show a progress bar.

    Returns:
        dict: ``frames``, ``elements``, ``fresh`` (frames labelled by this
        run), ``resumed_scenes`` and ``seconds`` (this run's labelling).

    Raises:
        ValueError: an unfinished run with other settings, or bad input
            (naming the frame).
    """
    data_root = osp.abspath(dataset.data_root)
    partial = out + '.partial'
    run = dict(generator=generator.settings(), data_root=data_root,
               split=split)
    done = _open_partial(partial, run)
    resumed = sum(map(len, done.values()))
    resumed_scenes = len(done)
    start = time.perf_counter()
    for scene, labels in generator.label_scenes(dataset, skip=done,
                                                progress=progress):
        done[scene] = {t: MapJSONSample.from_elements(t, e)
                       for t, e in labels.items()}
        dump_map_json(
            osp.join(partial, re.sub(r'[^\w.-]', '_', scene) + '.scene.json'),
            done[scene].values(), meta=dict(scene=scene), with_scores=False)
    seconds = time.perf_counter() - start
    labels = {}
    for samples in done.values():
        labels.update(samples)
    meta = dict(label_set=generator.label_set,
                generator=generator.settings(), data_root=data_root,
                split=split,
                source=_source_meta(dataset.data_root), frames=len(labels),
                seconds=round(seconds, 1))
    out_dir = osp.dirname(osp.abspath(out))
    os.makedirs(out_dir, exist_ok=True)
    dump_map_json(out, (labels[info['token']] for info in dataset.data_list),
                  meta=meta, with_scores=False)
    shutil.rmtree(partial)
    return dict(frames=len(labels),
                elements=sum(len(e.labels) for e in labels.values()),
                fresh=len(labels) - resumed, resumed_scenes=resumed_scenes,
                seconds=seconds)
