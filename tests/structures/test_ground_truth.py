"""What marks the 3D GT, and its refusal inside the weak-supervision
scope: by place (a data root's gt/ and gt/parts/), by the meta's mark
wherever a copy lies, and through the evaluators' reader for any file;
label sets and prediction files still load there."""
import os

import numpy as np
import pytest

from projects.maprf.evaluation import load_gt
from projects.maprf.structures import (GT_MARKER, GTAccessError,
                                       MapJSONSample, dump_map_json,
                                       is_gt_path, load_map_json)
from projects.maprf.utils import weak_supervision


def _write(path, meta):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    line = np.stack([np.arange(5.0), np.zeros(5), np.zeros(5)], 1)
    dump_map_json(path, [MapJSONSample('s/000', np.array([0]), [line])],
                  meta=meta, with_scores=False)
    return path


def test_gt_paths():
    assert is_gt_path('/data/root/gt/train.json')
    assert is_gt_path('/data/root/gt/parts/train/scene-1.json')
    assert not is_gt_path('/data/root/labels/ipm.json')
    assert not is_gt_path('/data/gt/root/labels/ipm.json')
    assert not is_gt_path('/data/root/gt')


def test_gt_refused_inside_the_scope_only(tmp_path):
    root = str(tmp_path)
    gt = _write(f'{root}/gt/train.json', {GT_MARKER: True})
    part = _write(f'{root}/gt/parts/train/s.json', {})
    copy = _write(f'{root}/elsewhere/labels.json', {GT_MARKER: True})
    labels = _write(f'{root}/labels/ipm.json', dict(label_set='ipm'))
    for path in (gt, part, copy, labels):
        assert len(load_map_json(path).samples) == 1
    assert len(load_gt(gt).samples) == 1
    with weak_supervision('IPMLabeler'):
        for path in (gt, part, copy):
            with pytest.raises(GTAccessError) as info:
                load_map_json(path)
            assert path in str(info.value)
            assert 'IPMLabeler' in str(info.value)
        assert len(load_map_json(labels).samples) == 1
        with pytest.raises(GTAccessError, match='labels/ipm.json'):
            load_gt(labels)  # read as GT: refused whatever it is
