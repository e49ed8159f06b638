"""prepare_label_set: a config's label set made on first use (before the
Runner), kept when it fits, refused or remade when it does not."""
import os
import os.path as osp

import pytest
from label_set_fixtures import CountingGenerator, Frames
from mmengine.config import Config

from projects.maprf.engine import prepare_label_set
from projects.maprf.registry import DATASETS, LABEL_GENERATORS
from projects.maprf.structures import load_map_json


@DATASETS.register_module(name='TestPrepFrames', force=True)
class _Frames(Frames):

    def __init__(self, data_root, label_file=None, label_expect=None,
                 pipeline=(), load_images=True, load_labels2d=True,
                 test_mode=False):
        super().__init__(data_root)


LABEL_GENERATORS.register_module(name='TestPrepGenerator', force=True,
                                 module=CountingGenerator)


def _cfg(root, out, offset=0.0, **label_set):
    return Config(dict(
        label_set=dict(generator=dict(type='TestPrepGenerator',
                                      offset=offset), **label_set),
        train_dataloader=dict(dataset=dict(type='TestPrepFrames',
                                           data_root=root,
                                           label_file=out))))


def test_made_on_first_use_then_kept(tmp_path):
    out = str(tmp_path / 'labels' / 'set.json')
    cfg = _cfg(str(tmp_path), out)
    prepare_label_set(cfg)
    labels = load_map_json(out)
    assert len(labels.samples) == 12
    assert labels.meta['generator']['offset'] == 0.0
    # the dataset is told what to check when it loads the set
    assert cfg.train_dataloader.dataset.label_expect == dict(
        label_set='counting',
        generator=dict(generator='CountingGenerator', offset=0.0))
    stamp = os.stat(out).st_mtime_ns
    prepare_label_set(_cfg(str(tmp_path), out))
    assert os.stat(out).st_mtime_ns == stamp  # fits: not made again


def test_a_set_made_otherwise_is_refused_or_remade(tmp_path):
    out = str(tmp_path / 'set.json')
    prepare_label_set(_cfg(str(tmp_path), out))
    with pytest.raises(ValueError, match=r'generator\.offset: recorded 0\.0'
                       r', asked 1\.0') as info:
        prepare_label_set(_cfg(str(tmp_path), out, offset=1.0))
    assert out in str(info.value) and 'regenerate' in str(info.value)
    prepare_label_set(_cfg(str(tmp_path), out, offset=1.0,
                           on_mismatch='regenerate'))
    assert load_map_json(out).meta['generator']['offset'] == 1.0


def test_bad_entries_are_named(tmp_path):
    with pytest.raises(ValueError, match='needs a generator'):
        prepare_label_set(Config(dict(label_set=dict(file='x'))))
    with pytest.raises(ValueError, match='on_mismatch'):
        prepare_label_set(_cfg(str(tmp_path), 'x.json', on_mismatch='ask'))
    cfg = _cfg(str(tmp_path), None)
    with pytest.raises(ValueError, match='has none'):
        prepare_label_set(cfg)
    prepare_label_set(Config(dict()))  # no label_set: nothing to do
    assert not osp.exists(tmp_path / 'x.json')
