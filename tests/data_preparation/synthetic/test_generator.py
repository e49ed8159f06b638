"""Creating a synthetic dataset: files, GT, determinism, resuming."""
import json
import os
import os.path as osp
import shutil
import threading

import cv2
import numpy as np
import pytest

from projects.maprf.data_preparation.converters import (frame_elements,
                                                        frame_writer, load_rig,
                                                        project_labels,
                                                        scale_rig)
from projects.maprf.datasets.info_schema import check_frame
from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                       build_scene,
                                                       create_synthetic)
from projects.maprf.data_preparation.synthetic.generator import SPLIT_IDS
from projects.maprf.structures import NO_CLASS, load_map_json

SETTINGS = WorldSettings(image_scale=0.03, frames=20)


def make(root, scenes=None, settings=SETTINGS, seed=0):
    create_synthetic(str(root), settings, scenes or dict(train=2, val=1),
                     seed, progress=False)


def test_dataset_files_and_gt(tmp_path):
    make(tmp_path)
    infos = json.load(open(tmp_path / 'infos' / 'train.json'))['frames']
    assert len(infos) == 40
    for frame in infos:  # the one schema of frame and camera entries
        check_frame(frame, 'infos/train.json')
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
    with open(tmp_path / 'meta.json') as f:
        assert json.load(f)['ego_height'] == 0.0


def test_labels_at_the_label_scale_show_what_the_annotator_sees(tmp_path):
    make(tmp_path, dict(train=1, val=1))
    infos = json.load(open(tmp_path / 'infos' / 'train.json'))['frames']
    world, poses, _ = build_scene(
        np.random.default_rng([0, SPLIT_IDS['train'], 0]), SETTINGS)
    image_rig = load_rig(SETTINGS.rig, SETTINGS.image_scale)
    rig = scale_rig(image_rig, 3)
    beyond = 0
    for frame, pose in zip(infos[::5], poses[::5]):
        # the GT's pieces, unhidden, grown by 2 pixels
        in_range, _ = project_labels(
            frame_elements(world.elements, pose, SETTINGS.pc_range), rig,
            width=6)
        for k, cam in enumerate(frame['cams']):
            size = cam['label_width'], cam['label_height']
            assert size == (3 * cam['width'], 3 * cam['height'])
            assert np.allclose(np.array(cam['label_K']), rig.K[k])
            semantic = cv2.imread(str(tmp_path / cam['semantic']),
                                  cv2.IMREAD_UNCHANGED)
            assert semantic.shape[::-1] == size
            beyond += ((semantic != NO_CLASS) &
                       (in_range[k] == NO_CLASS)).sum()
    # elements outside the perception range are labelled
    assert beyond > 50, beyond


def test_labels_at_the_image_scale(tmp_path):
    make(tmp_path, dict(train=1), WorldSettings(image_scale=0.03, frames=20,
                                                label_scale=1))
    cam = json.load(open(tmp_path / 'infos' / 'train.json'))['frames'][0][
        'cams'][0]
    assert (cam['label_width'], cam['label_height']) == (cam['width'],
                                                         cam['height'])
    assert cam['label_K'] == cam['K']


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
    original = frame_writer.project_labels
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 25:  # the 5th frame of the second scene
            raise KeyboardInterrupt
        return original(*args, **kwargs)

    monkeypatch.setattr(frame_writer, 'project_labels', interrupted)
    with pytest.raises(KeyboardInterrupt):
        make(tmp_path)
    assert osp.isfile(tmp_path / 'train/syn-train-0000/frames.json')
    # the interrupted scene's partial folder is removed, nothing is left
    assert os.listdir(tmp_path / 'train') == ['syn-train-0000']
    assert not osp.exists(tmp_path / 'gt/parts/train/syn-train-0001.json')
    assert not osp.exists(tmp_path / 'infos/train.json')
    monkeypatch.setattr(frame_writer, 'project_labels', original)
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
    make(tmp_path, dict(train=1, val=1))
    before = open(tmp_path / 'infos/train.json').read()
    shutil.rmtree(tmp_path / 'gt')
    make(tmp_path, dict(train=1, val=1))
    assert open(tmp_path / 'infos/train.json').read() == before
    assert osp.isfile(tmp_path / 'gt/train.json')
    assert not [n for n in os.listdir(tmp_path / 'train')
                if n.startswith('.')]


@pytest.mark.parametrize('split', ['../evil', 'a/b', '.hidden'])
def test_split_names_that_are_not_file_names(tmp_path, split):
    root = tmp_path / 'root'
    with pytest.raises(ValueError, match='cannot be a file name') as info:
        make(root, {split: 1})
    assert repr(split) in str(info.value)
    assert os.listdir(tmp_path) == []  # nothing written, in or beside root


def test_a_split_the_world_does_not_know(tmp_path):
    root = tmp_path / 'root'
    with pytest.raises(ValueError, match="'trainval'.*splits"):
        make(root, {'train': 1, 'trainval': 1})
    assert os.listdir(tmp_path) == []  # nothing written, not even train


def test_processes_share_the_generation_by_scene(tmp_path):
    """Two processes of a run (threads here), each making its share of
    the scenes with no barrier, write what one process writes."""
    alone, shared = tmp_path / 'alone', tmp_path / 'shared'
    make(alone)
    errors = []

    def rank(r):
        try:
            create_synthetic(str(shared), SETTINGS, dict(train=2, val=1), 0,
                             progress=False, rank=r, world_size=2)
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=rank, args=(r, )) for r in (1, 0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not errors and not any(t.is_alive() for t in threads)
    for split in ('train', 'val'):
        for folder in ('infos', 'gt'):
            a = json.load(open(alone / folder / f'{split}.json'))
            b = json.load(open(shared / folder / f'{split}.json'))
            assert a == b, (folder, split)


def test_forked_workers_write_what_one_process_writes(tmp_path):
    alone, shared = tmp_path / 'alone', tmp_path / 'shared'
    make(alone)
    create_synthetic(str(shared), SETTINGS, dict(train=2, val=1), 0,
                     progress=False, workers=2)
    for split in ('train', 'val'):
        for folder in ('infos', 'gt'):
            a = json.load(open(alone / folder / f'{split}.json'))
            b = json.load(open(shared / folder / f'{split}.json'))
            assert a == b, (folder, split)
