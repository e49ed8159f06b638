"""Creating a synthetic dataset: files, GT, determinism, resuming."""
import json
import os
import os.path as osp

import numpy as np
import pytest

from projects.maprf.datasets.synthetic import (WorldSettings,
                                               create_synthetic)
from projects.maprf.datasets.synthetic import generator
from projects.maprf.structures import load_map_json

SETTINGS = WorldSettings(image_scale=0.03, frames=20)


def make(root, scenes=None, settings=SETTINGS, seed=0):
    create_synthetic(str(root), settings, scenes or dict(train=2, val=1),
                     seed, progress=False)


def test_dataset_files_and_gt(tmp_path):
    make(tmp_path)
    infos = json.load(open(tmp_path / 'infos' / 'train.json'))['frames']
    assert len(infos) == 40
    frame = infos[12]
    assert frame['token'] == 'syn-train-0000/012'
    assert len(frame['cams']) == 6
    assert set(frame['neighbours']) == {'-2.0', '2.0'}
    for cam in frame['cams']:
        for key in ('image', 'semantic', 'instance'):
            assert osp.isfile(tmp_path / cam[key])
    gt = load_map_json(tmp_path / 'gt' / 'train.json')
    assert list(gt.samples) == [f['token'] for f in infos]
    assert gt.dims == 3
    val = json.load(open(tmp_path / 'infos' / 'val.json'))['frames']
    assert val[0]['token'] == 'syn-val-0000/000'
    # no GT in the info files
    assert 'elements' not in json.dumps(infos)


def test_hilly_gt_leaves_the_ego_plane(tmp_path):
    make(tmp_path, dict(train=3, val=1))
    gt = load_map_json(tmp_path / 'gt' / 'train.json')
    spans = [np.ptp(np.concatenate([p[:, 2] for p in s.polylines]))
             for s in gt.samples.values() if len(s)]
    assert max(spans) > 1.0
    inside = np.concatenate([p for s in gt.samples.values()
                             for p in s.polylines])
    assert (np.abs(inside[:, 0]) <= 30 + 1e-9).all()
    assert (np.abs(inside[:, 1]) <= 15 + 1e-9).all()


def test_deterministic_for_a_seed(tmp_path):
    make(tmp_path / 'a', dict(train=1, val=1))
    make(tmp_path / 'b', dict(train=1, val=1))
    rel = 'train/syn-train-0000/007/CAM_FRONT.jpg'
    assert open(tmp_path / 'a' / rel, 'rb').read() == open(
        tmp_path / 'b' / rel, 'rb').read()
    assert open(tmp_path / 'a/gt/train.json').read() == open(
        tmp_path / 'b/gt/train.json').read()
    make(tmp_path / 'c', dict(train=1, val=1), seed=1)
    assert open(tmp_path / 'a' / rel, 'rb').read() != open(
        tmp_path / 'c' / rel, 'rb').read()


def test_interrupted_generation_resumes(tmp_path, monkeypatch):
    original = generator.project_labels
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 25:  # the 5th frame of the second scene
            raise KeyboardInterrupt
        return original(*args, **kwargs)

    monkeypatch.setattr(generator, 'project_labels', interrupted)
    with pytest.raises(KeyboardInterrupt):
        make(tmp_path)
    assert osp.isfile(tmp_path / 'train/syn-train-0000/frames.json')
    assert osp.isdir(tmp_path / 'train/.syn-train-0001.partial')
    assert not osp.exists(tmp_path / 'train/syn-train-0001')
    assert not osp.exists(tmp_path / 'infos/train.json')
    monkeypatch.setattr(generator, 'project_labels', original)
    first = os.path.getmtime(tmp_path / 'train/syn-train-0000/frames.json')
    make(tmp_path)
    assert os.path.getmtime(
        tmp_path / 'train/syn-train-0000/frames.json') == first  # kept
    assert osp.isfile(tmp_path / 'infos/train.json')
    assert not [n for n in os.listdir(tmp_path / 'train') if 'partial' in n]


def test_other_settings_are_refused(tmp_path):
    make(tmp_path, dict(train=1, val=1))
    with pytest.raises(ValueError, match='other world settings'):
        make(tmp_path, dict(train=1, val=1),
             WorldSettings(image_scale=0.03, frames=20, terrain='flat'))
    with pytest.raises(ValueError, match='20 to 100 frames'):
        WorldSettings(frames=10)


def test_regenerating_after_the_gt_was_deleted(tmp_path):
    import shutil
    make(tmp_path, dict(train=1, val=1))
    before = open(tmp_path / 'infos/train.json').read()
    shutil.rmtree(tmp_path / 'gt')
    make(tmp_path, dict(train=1, val=1))
    assert open(tmp_path / 'infos/train.json').read() == before
    assert osp.isfile(tmp_path / 'gt/train.json')
    assert not [n for n in os.listdir(tmp_path / 'train')
                if n.startswith('.')]
