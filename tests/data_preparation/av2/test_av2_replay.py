"""The Argoverse 2 replay renders a real log's map, ground height, poses and
calibration (fixture: tests/data/av2, a real Pittsburgh log without
images), as a data root or as an Argoverse 2 sensor log that the real
converter reads."""
import json
import os
import os.path as osp
import shutil

import cv2
import numpy as np
import pytest

pytest.importorskip('av2')

from projects.maprf.datasets import BaseMapDataset  # noqa: E402
from projects.maprf.data_preparation.av2 import (  # noqa: E402
    RING_CAMERAS, AV2Settings, convert_av2, create_replay, load_av2_log,
    read_poses, read_ring_rig, write_replay_log)
from projects.maprf.data_preparation.synthetic import (  # noqa: E402
    WorldSettings)
from projects.maprf.structures import load_map_json  # noqa: E402

LOG = osp.join(osp.dirname(__file__), '..', '..', 'data', 'av2',
               '7fab2350-7eaf-3b7e-a39d-6937a4c1bede')
SETTINGS = WorldSettings(rig='av2', image_scale=0.03)


@pytest.fixture(scope='module')
def replay(tmp_path_factory):
    root = str(tmp_path_factory.mktemp('replay'))
    create_replay(root, [LOG], 0, SETTINGS)
    return root


def test_real_log_geometry(replay):
    dataset = BaseMapDataset(replay, 'infos/train.json')
    assert len(dataset) == 160  # 16 s at 10 Hz
    sample = dataset[80]
    names = [c['name'] for c in sample['cams']]
    assert len(names) == 7 and names[0] == 'ring_front_center'
    # the log's own calibration, scaled: the front centre camera is portrait
    assert sample['cams'][0]['image'].shape[0] > sample['cams'][0][
        'image'].shape[1]
    gt = load_map_json(osp.join(replay, 'gt', 'train.json'))
    classes = np.concatenate([s.labels for s in gt.samples.values()])
    assert set(classes) == {0, 1, 2}
    # the real junction: four crossings around it in one frame
    assert max((s.labels == 1).sum() for s in gt.samples.values()) >= 4
    # real elevation: the ground is not the ego plane everywhere
    z = np.concatenate([p[:, 2] for s in gt.samples.values()
                        for p in s.polylines])
    assert np.ptp(z) > 0.5
    crossing_pixels = sum((lab['semantic'] == 1).sum()
                          for lab in sample['labels2d'])
    assert crossing_pixels > 0
    assert osp.isfile(osp.join(replay, 'gt', 'val.json'))


def test_the_ego_height_is_measured(replay):
    with open(osp.join(replay, 'meta.json')) as f:
        meta = json.load(f)
    # AV2's ego origin is the rear axle's centre, about 0.33 m up
    assert 0.30 < meta['ego_height'] < 0.36
    assert meta['settings']['label_scale'] == 3


def test_zebras_are_painted():
    import shapely
    world = load_av2_log(LOG, SETTINGS).world
    raster = world.raster
    rows, cols = np.mgrid[0:raster.height.shape[0]:4,
                          0:raster.height.shape[1]:4]
    xy = raster.origin + np.stack([cols, rows], -1) * raster.resolution
    bright = raster.albedo[rows, cols].mean(-1) > 0.6
    checked = 0
    for element in world.elements:
        if element.label != 1:
            continue
        inside = shapely.contains_xy(shapely.Polygon(element.points[:, :2]),
                                     xy[..., 0], xy[..., 1])
        if inside.sum() < 20:  # outside the rendered area
            continue
        assert bright[inside].mean() > 0.3  # white bars, not bare asphalt
        checked += 1
    assert checked >= 4


def test_broken_logs_are_named(tmp_path):
    broken = str(tmp_path / 'log')
    shutil.copytree(LOG, broken)
    shutil.rmtree(osp.join(broken, 'map'))
    with pytest.raises(FileNotFoundError, match='missing map') as info:
        load_av2_log(broken, SETTINGS)
    assert broken in str(info.value)
    shutil.copytree(osp.join(LOG, 'map'), osp.join(broken, 'map'))
    with open(osp.join(broken, 'city_SE3_egovehicle.feather'), 'wb') as f:
        f.write(b'not a feather file')
    with pytest.raises(ValueError, match='cannot read the feather') as info:
        load_av2_log(broken, SETTINGS)
    assert broken in str(info.value)


@pytest.fixture(scope='module')
def sensor_log(tmp_path_factory):
    """The replay written as an Argoverse 2 sensor log: (root, folder)."""
    root = str(tmp_path_factory.mktemp('sensor_log') / 'av2')
    return root, write_replay_log(LOG, root, 'val', SETTINGS)


def test_the_replay_as_a_sensor_log_converts_with_its_images(sensor_log,
                                                             tmp_path):
    root, folder = sensor_log
    assert folder == osp.join(root, 'val', osp.basename(LOG))
    assert sorted(os.listdir(folder)) == [
        'calibration', 'city_SE3_egovehicle.feather', 'map', 'sensors']
    stamps = read_poses(folder)[0]
    frames = sorted(os.listdir(osp.join(folder, 'sensors', 'lidar')))
    assert len(frames) == 160 and set(int(f[:-8]) for f in frames) <= set(
        stamps)
    rig, distortion = read_ring_rig(folder, RING_CAMERAS)
    assert (distortion == 0).all()
    full, _ = read_ring_rig(LOG, RING_CAMERAS)  # the log's own cameras
    assert np.allclose(rig.cam2ego, full.cam2ego, atol=1e-9)
    assert tuple(rig.sizes[0]) == (46, 61)  # portrait, 0.03 x 1550 x 2048
    out = str(tmp_path / 'converted')
    summary = convert_av2(root, out, AV2Settings(max_frames=6),
                          progress=False)
    assert summary == {'val': dict(logs=1, frames=6, discarded=0)}
    dataset = BaseMapDataset(out, 'infos/val.json')
    sample = dataset[2]
    front = sample['cams'][0]
    assert osp.islink(dataset.data_list[2]['cams'][0]['image'])  # linked
    assert front['image'].shape == (61, 46, 3)
    assert front['label_size'] == (46, 61)  # the rendered resolution
    sky = front['image'][:5].mean((0, 1))
    assert sky[2] > sky[0]  # the rendered sky, blue over red
    assert sum((lab['semantic'] != 255).sum()
               for lab in sample['labels2d']) > 100
    with open(osp.join(out, 'meta.json')) as f:
        assert 0.30 < json.load(f)['ego_height'] < 0.36
    image = cv2.imread(osp.join(folder, 'sensors', 'cameras',
                                'ring_side_left', frames[2][:-8] + '.jpg'))
    assert image.shape == (46, 61, 3)


def _labels_by_camera(sample):
    return {c['name']: lab['semantic']
            for c, lab in zip(sample['cams'], sample['labels2d'])}


def _agreement(replay, converted, frames):
    """IoU of the labelled pixels of the replay's and the converted
    frames (one class), per camera by name, and the two GT files."""
    a = BaseMapDataset(replay, 'infos/train.json')
    b = BaseMapDataset(converted, 'infos/val.json')
    inter = union = 0
    for i in range(frames):
        ours, theirs = _labels_by_camera(a[i]), _labels_by_camera(b[i])
        assert set(ours) == set(theirs)
        for name, sem in ours.items():
            assert sem.shape == theirs[name].shape  # the replay's scale
            drawn_a, drawn_b = sem != 255, theirs[name] != 255
            inter += (drawn_a & drawn_b & (sem == theirs[name])).sum()
            union += (drawn_a | drawn_b).sum()
    gt_a = load_map_json(osp.join(replay, 'gt', 'train.json')).samples
    gt_b = load_map_json(osp.join(converted, 'gt', 'val.json')).samples
    return inter / union, list(gt_a.values())[:frames], list(gt_b.values())


@pytest.mark.parametrize('heights', ['map', 'raster'])
def test_one_log_gives_one_answer(replay, sensor_log, tmp_path, monkeypatch,
                                  heights):
    """The log replayed directly and the same log written as a sensor log
    and converted at the replay's label scale: the same GT elements and
    the same 2D labels, but for the elements' heights (the converter keeps
    the map's own, the replay the ground raster's it renders on: a few
    centimetres, a fraction of a label line). With the raster's heights
    in the converter too, the labels are the replay's to the pixel."""
    if heights == 'raster':
        from projects.maprf.data_preparation.av2 import (frames,
                                                         read_ground_height)
        ground, extract = read_ground_height(LOG), frames.log_map_elements

        def on_the_raster(avm):
            elements = extract(avm)
            for e in elements:
                e.points[:, 2] = ground(e.points[:, 0], e.points[:, 1])
            return elements

        monkeypatch.setattr(frames, 'log_map_elements', on_the_raster)
    out = str(tmp_path / 'converted')
    convert_av2(sensor_log[0], out, AV2Settings(
        max_frames=6, label_scale=SETTINGS.label_scale,
        label_width=SETTINGS.label_width), progress=False)
    iou, gt_replay, gt_converted = _agreement(replay, out, 6)
    assert len(gt_converted) == 6
    for a, b in zip(gt_replay, gt_converted):
        assert list(a.labels) == list(b.labels)
        for p, q in zip(a.polylines, b.polylines):
            assert np.abs(p[:, :2] - q[:, :2]).max() < 0.02
            assert np.abs(p[:, 2] - q[:, 2]).max() < (
                0.1 if heights == 'map' else 1e-6)
    assert iou > (0.8 if heights == 'map' else 0.999), iou
