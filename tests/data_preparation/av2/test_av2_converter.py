"""Converting the real AV2 fixture log without images: info and GT files
in the sample contract, projected 2D labels where the drivable area
projects (at the cameras' resolution by default, of what the annotator
sees), the ego height, neighbours, resuming, split files and bad
input."""
import json
import os
import os.path as osp
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import shapely

pytest.importorskip('av2')

from projects.maprf.data_preparation.av2 import (  # noqa: E402
    AV2Settings, convert_av2, read_ring_rig)
from projects.maprf.datasets.info_schema import check_frame  # noqa: E402
from projects.maprf.structures import load_map_json  # noqa: E402
from projection_checks import drivable_masks  # noqa: E402

LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def _settings(**kwargs):
    """No images; labels at the image scale unless asked (small files)."""
    kwargs.setdefault('label_scale', kwargs.get('image_scale', 1.0))
    return AV2Settings(images=False, **kwargs)


@pytest.fixture(scope='module')
def converted(av2_root, tmp_path_factory):
    root = av2_root
    out = str(tmp_path_factory.mktemp('av2_out'))
    summary = convert_av2(root, out, _settings(image_scale=0.2),
                          progress=False)
    return out, summary


def test_info_and_gt_files(converted):
    out, summary = converted
    assert summary == {'val': dict(logs=1, frames=2, discarded=0)}
    with open(osp.join(out, 'infos', 'val.json')) as f:
        frames = json.load(f)['frames']
    for frame in frames:  # the one schema of frame and camera entries
        check_frame(frame, 'infos/val.json')
    frame = frames[0]
    assert frame['token'] == f'{LOG_ID}/000' and frame['scene'] == LOG_ID
    assert set(frame) == {'token', 'scene', 'frame_index', 'timestamp',
                          'ego2global', 'cams', 'neighbours'}
    assert set(frame['neighbours']) == {'-2.0', '2.0'}
    assert [c['name'] for c in frame['cams']][:3] == [
        'ring_front_center', 'ring_front_right', 'ring_front_left']
    cam = frame['cams'][0]
    assert (cam['width'], cam['height']) == (310, 410)  # portrait, x 0.2
    assert cam['image'] == f'val/{LOG_ID}/000/ring_front_center.jpg'
    assert not osp.exists(osp.join(out, cam['image']))  # --no-images
    gt = load_map_json(osp.join(out, 'gt', 'val.json'))
    assert list(gt.samples) == [f['token'] for f in frames]
    for sample in gt.samples.values():
        counts = np.bincount(sample.labels, minlength=3)
        # a junction: painted lines, crossings and curbs all around
        assert counts[0] >= 2 and counts[1] >= 2 and counts[2] >= 2
        points = np.concatenate(sample.polylines)
        assert (points[:, :3].min(0) >= np.array(PC_RANGE[:3]) - 1e-6).all()
        assert (points[:, :3].max(0) <= np.array(PC_RANGE[3:]) + 1e-6).all()
        for label, line in zip(sample.labels, sample.polylines):
            if label == 1 and np.abs(line[:, :2]).max() < 14:
                assert np.allclose(line[0], line[-1])  # a whole crossing
    with open(osp.join(out, 'meta.json')) as f:
        meta = json.load(f)
    # the rear axle's centre rides about 0.33 m above the ground, measured
    # from the log's own LiDAR (the HD map is not read for it)
    assert meta['ego_height_source'] == 'lidar'
    assert 0.30 < meta['ego_height'] < 0.36


def test_the_ego_height_comes_from_the_lidar_not_the_map(av2_log,
                                                         monkeypatch):
    """The LiDAR's ground beside the car agrees with the map's ground
    under the poses to 2 cm on the fixture log, and the reading does not
    touch the map: with the ground raster made unreadable it is the same;
    a log without sweeps falls back to the map and says so."""
    from projects.maprf.data_preparation.av2 import (ego_height,
                                                     lidar_ego_height,
                                                     read_ground_height,
                                                     read_poses)
    from projects.maprf.data_preparation.av2 import frames as av2_frames
    from projects.maprf.data_preparation.av2 import log_reader
    _, poses = read_poses(av2_log)
    from_map = ego_height(poses, read_ground_height(av2_log))
    from_lidar = lidar_ego_height(av2_log)
    assert abs(from_lidar - from_map) < 0.02, (from_lidar, from_map)

    def no_map(*args, **kwargs):
        raise AssertionError('the ego height read the map')

    monkeypatch.setattr(av2_frames, 'ego_height', no_map)
    log = av2_frames.read_log(av2_log, images=False)
    assert (log.ego_height, log.ego_height_source) == (from_lidar, 'lidar')
    monkeypatch.setattr(av2_frames, 'lidar_ego_height', lambda d: None)
    monkeypatch.setattr(av2_frames, 'ego_height', ego_height)
    log = av2_frames.read_log(av2_log, images=False)
    assert (log.ego_height, log.ego_height_source) == (from_map, 'map')
    assert log_reader.lidar_ego_height(str(av2_log) + '-none') is None


def test_sweeps_without_returns_leave_the_ego_height_to_the_map(
        av2_log, tmp_path):
    """A replay written as a sensor log marks its frames with sweep files
    that hold no returns: no LiDAR height, the map's instead; a real
    sweep without a return in the ring is an error naming it."""
    import pandas as pd

    from projects.maprf.data_preparation.av2 import lidar_ego_height
    lidar = tmp_path / 'log' / 'sensors' / 'lidar'
    lidar.mkdir(parents=True)
    empty = dict(x=np.zeros(0, np.float32), y=np.zeros(0, np.float32),
                 z=np.zeros(0, np.float32))
    pd.DataFrame(empty).to_feather(lidar / '100.feather')
    assert lidar_ego_height(str(tmp_path / 'log')) is None
    far = dict(x=np.full(5, 20.0, np.float32), y=np.zeros(5, np.float32),
               z=np.zeros(5, np.float32))
    pd.DataFrame(far).to_feather(lidar / '200.feather')
    with pytest.raises(ValueError, match='200.feather: no LiDAR returns'):
        lidar_ego_height(str(tmp_path / 'log'))


def test_labels_at_the_cameras_resolution_beyond_the_range(av2_root,
                                                           tmp_path):
    out = str(tmp_path / 'out')
    small_range = (-5.0, -5.0, -5.0, 5.0, 5.0, 3.0)
    convert_av2(av2_root, out, AV2Settings(
        images=False, image_scale=0.05, pc_range=small_range,
        frames_from='poses', max_frames=1), progress=False)
    with open(osp.join(out, 'infos', 'val.json')) as f:
        frame = json.load(f)['frames'][0]
    front = frame['cams'][0]
    assert (front['width'], front['height']) == (78, 102)
    assert (front['label_width'], front['label_height']) == (1550, 2048)
    rig, _ = read_ring_rig(osp.join(av2_root, 'val', LOG_ID))
    assert np.allclose(front['label_K'], rig.K[0])
    gt = load_map_json(osp.join(out, 'gt', 'val.json')).samples[
        frame['token']]
    ids = set()
    for cam in frame['cams']:
        instance = cv2.imread(osp.join(out, cam['instance']), -1)
        assert instance.shape == (cam['label_height'], cam['label_width'])
        ids |= set(np.unique(instance[instance > 0]).tolist())
    # the annotator labels what it sees, not what the 10 m range holds
    assert len(ids) > 2 * len(gt)


def test_instance_ids_are_consistent(converted):
    out, _ = converted
    with open(osp.join(out, 'infos', 'val.json')) as f:
        frames = json.load(f)['frames']
    owner = {}
    for frame in frames:
        for cam in frame['cams']:
            semantic = cv2.imread(osp.join(out, cam['semantic']), -1)
            instance = cv2.imread(osp.join(out, cam['instance']), -1)
            assert semantic.dtype == np.uint8 and instance.dtype == np.uint16
            assert semantic.shape == (cam['height'], cam['width'])
            assert ((semantic == 255) == (instance == 0)).all()
            for i, c in set(zip(instance[instance > 0].tolist(),
                                semantic[instance > 0].tolist())):
                assert owner.setdefault(i, c) == c
    assert len(owner) >= 8 and set(owner.values()) == {0, 1, 2}


def _ground_grid(av2_root, frame):
    """Ego-frame points of the ground-height surface under an 8 cm grid
    around the ego, and whether each is in the drivable area."""
    from av2.map.map_api import ArgoverseStaticMap
    avm = ArgoverseStaticMap.from_map_dir(
        Path(av2_root, 'val', LOG_ID, 'map'), build_raster=True)
    area = shapely.union_all([shapely.Polygon(a.xyz[:, :2]).buffer(0)
                              for a in avm.vector_drivable_areas.values()])
    # as far as the annotator labels (60 m from the camera)
    x, y = np.meshgrid(np.arange(-62, 62, 0.08), np.arange(-62, 62, 0.08))
    ego = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    pose = np.array(frame['ego2global'])
    city = ego @ pose[:3, :3].T + pose[:3, 3]
    city[:, 2] = avm.raster_ground_height_layer.get_ground_height_at_xy(city)
    city = city[np.isfinite(city[:, 2])]
    inside = shapely.contains_xy(area, city[:, 0], city[:, 1])
    return (city - pose[:3, 3]) @ pose[:3, :3], inside


def test_boundaries_land_where_the_drivable_area_ends(av2_root, converted):
    out, _ = converted
    with open(osp.join(out, 'infos', 'val.json')) as f:
        frame = json.load(f)['frames'][0]
    ego, inside = _ground_grid(av2_root, frame)
    checked = 0
    for cam in frame['cams']:
        semantic = cv2.imread(osp.join(out, cam['semantic']), -1)
        boundary = semantic == 2
        if boundary.sum() < 100:
            continue
        road, off_road = drivable_masks(ego, inside, cam)
        edge = road & off_road
        # the boundary labels lie on the projected edge of the road ...
        assert edge[boundary].mean() > 0.9, cam['name']
        # ... which is a small part of the image
        assert edge.mean() < 0.1
        checked += 1
    assert checked >= 5


def test_neighbours_and_resuming(av2_root, tmp_path):
    root = av2_root
    out = str(tmp_path / 'out')
    settings = _settings(image_scale=0.05, frames_from='poses',
                         frame_stride=5)
    convert_av2(root, out, settings, progress=False)
    with open(osp.join(out, 'infos', 'val.json')) as f:
        frames = json.load(f)['frames']
    assert len(frames) == 32  # 16 s at 2 Hz
    stamps = {f['token']: f['timestamp'] for f in frames}
    middle = frames[16]
    for offset, token in middle['neighbours'].items():
        assert abs(stamps[token] - middle['timestamp'] - float(offset)) < 0.3
    assert frames[0]['neighbours']['-2.0'] is None
    part = osp.join(out, 'val', LOG_ID, 'frames.json')
    before = os.stat(part).st_mtime_ns
    convert_av2(root, out, settings, progress=False)  # finished: skipped
    assert os.stat(part).st_mtime_ns == before
    with pytest.raises(ValueError, match='other world settings'):
        convert_av2(root, out, AV2Settings(images=False), progress=False)


def test_split_file(av2_root, tmp_path):
    root = av2_root
    split_file = str(tmp_path / 'split.json')
    with open(split_file, 'w') as f:
        json.dump({'train_geo': [LOG_ID]}, f)
    out = str(tmp_path / 'out')
    convert_av2(root, out, _settings(image_scale=0.05),
                split_file, progress=False)
    assert osp.isfile(osp.join(out, 'infos', 'train_geo.json'))
    assert osp.isfile(osp.join(out, 'gt', 'train_geo.json'))
    assert not osp.exists(osp.join(out, 'infos', 'val.json'))
    with open(split_file, 'w') as f:
        json.dump({'0000-missing-log': 'val'}, f)
    with pytest.raises(FileNotFoundError, match='0000-missing-log'):
        convert_av2(root, out, AV2Settings(images=False), split_file)
    with open(split_file, 'w') as f:
        f.write('{"truncated": ')
    with pytest.raises(ValueError,
                       match='split file.*not valid JSON') as info:
        convert_av2(root, out, AV2Settings(images=False), split_file)
    assert split_file in str(info.value)


@pytest.mark.parametrize('spec, bad', [
    ({'../../etc': [LOG_ID]}, '../../etc'),
    ({'a/b': [LOG_ID]}, 'a/b'),
    ({'train': ['../' + LOG_ID]}, '../' + LOG_ID),
    ({LOG_ID: '.hidden'}, '.hidden'),
])
def test_malicious_split_file_is_refused(av2_root, tmp_path, spec, bad):
    split_file = str(tmp_path / 'split.json')
    with open(split_file, 'w') as f:
        json.dump(spec, f)
    out = tmp_path / 'deep' / 'out'
    with pytest.raises(ValueError, match='cannot be a file name') as info:
        convert_av2(av2_root, str(out), _settings(image_scale=0.05),
                    split_file, progress=False)
    assert split_file in str(info.value) and repr(bad) in str(info.value)
    assert os.listdir(tmp_path) == ['split.json']  # nothing written


def test_bad_logs_leave_nothing_behind(av2_root, tmp_path):
    source = osp.join(av2_root, 'val', LOG_ID)
    root = tmp_path / 'root'
    log = str(root / 'val' / LOG_ID)
    shutil.copytree(source, log)
    out = str(tmp_path / 'out')
    settings = _settings(image_scale=0.05)
    broken = osp.join(log, 'calibration', 'egovehicle_SE3_sensor.feather')
    with open(broken, 'wb') as f:
        f.write(b'\x00' * 64)
    with pytest.raises(ValueError, match='cannot read') as info:
        convert_av2(str(root), out, settings, progress=False)
    assert broken in str(info.value)
    assert not osp.exists(out) or os.listdir(out) in ([], ['val'])
    if osp.isdir(osp.join(out, 'val')):
        assert os.listdir(osp.join(out, 'val')) == []
    shutil.copy(osp.join(source, 'calibration',
                         'egovehicle_SE3_sensor.feather'), broken)
    shutil.rmtree(osp.join(log, 'map'))
    with pytest.raises(FileNotFoundError, match='log_map_archive'):
        convert_av2(str(root), out, settings, progress=False)
    shutil.copytree(osp.join(source, 'map'), osp.join(log, 'map'))
    with pytest.raises(FileNotFoundError, match='no camera images') as info:
        convert_av2(str(root), str(tmp_path / 'img'),
                    AV2Settings(frames_from='poses', max_frames=2),
                    progress=False)
    assert osp.join(log, 'sensors', 'cameras', 'ring_front_center') in str(
        info.value)
    assert not osp.exists(tmp_path / 'img' / 'meta.json')


def test_camera_images_are_matched(av2_root, tmp_path):
    from projects.maprf.data_preparation.av2 import (RING_CAMERAS, read_poses,
                                                     resample_timestamps)
    source = osp.join(av2_root, 'val', LOG_ID)
    log = tmp_path / 'root' / 'val' / LOG_ID
    os.makedirs(log)
    for name in ('calibration', 'map', 'city_SE3_egovehicle.feather'):
        os.symlink(osp.join(source, name), log / name)
    stamps = resample_timestamps(read_poses(str(log))[0], 10.0)[:3]
    for k, name in enumerate(RING_CAMERAS):
        os.makedirs(log / 'sensors' / 'cameras' / name)
        size = (2048, 1550) if k else (1550, 2048)
        image = np.full((size[1], size[0], 3), 40 * k, np.uint8)
        # the third frame's side camera is 40 ms late: out of sync
        for f, t in enumerate(stamps):
            late = 40 if f == 2 and name == 'ring_side_left' else 10
            cv2.imwrite(str(log / 'sensors' / 'cameras' / name /
                            f'{t + late * 1000000}.jpg'), image)
    for scale, linked in ((1.0, True), (0.05, False)):
        out = str(tmp_path / f'out{scale}')
        summary = convert_av2(
            str(tmp_path / 'root'), out,
            AV2Settings(image_scale=scale, frames_from='poses',
                        max_frames=3, undistort=not linked),
            progress=False)
        assert summary['val']['frames'] == 2
        assert summary['val']['discarded'] == 1
        with open(osp.join(out, 'infos', 'val.json')) as f:
            cam = json.load(f)['frames'][1]['cams'][2]
        path = osp.join(out, cam['image'])
        assert osp.islink(path) == linked
        image = cv2.imread(path)
        assert image.shape == (cam['height'], cam['width'], 3)
        assert abs(int(image[image.shape[0] // 2, image.shape[1] // 2, 0])
                   - 80) <= 2
