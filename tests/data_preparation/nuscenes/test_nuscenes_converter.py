"""Converting the real nuScenes scene-0061 keyframe (6 real images, one
LiDAR sweep) with a small one-north map expansion built from the real
drivable area: info and GT files in the sample contract, motion-
compensated cameras, LiDAR heights, projected boundaries on the drivable
area's edge and on the visible curbs, resuming, split files."""
import json
import os
import os.path as osp

import cv2
import numpy as np
import pytest
import shapely
from nuscenes_layout import KEYFRAME, LIDAR_POSE
from pyquaternion import Quaternion
from scipy.spatial import cKDTree

from projects.maprf.datasets.info_schema import check_frame
from projects.maprf.data_preparation.nuscenes import (NuScenesSettings,
                                                      convert_nuscenes,
                                                      load_sweep)
from projects.maprf.structures import load_map_json
from projection_checks import drivable_masks  # noqa: E402

SCENE = 'scene-0061'
CAMERAS = ('CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_FRONT_LEFT', 'CAM_BACK',
           'CAM_BACK_LEFT', 'CAM_BACK_RIGHT')
PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
LIDAR_FILE = osp.join(KEYFRAME, 'original', 'LIDAR_TOP',
                      'n015-2018-07-24-11-22-45+0800__LIDAR_TOP__'
                      '1532402927647951.pcd.bin')

pytest.importorskip('nuscenes')


@pytest.fixture(scope='module')
def converted(nuscenes_root, tmp_path_factory):
    out = str(tmp_path_factory.mktemp('nuscenes_out'))
    summary = convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                               NuScenesSettings(), progress=False)
    with open(osp.join(out, 'infos', 'train.json')) as f:
        frame = json.load(f)['frames'][0]
    return out, summary, frame


def _table(name):
    with open(osp.join(KEYFRAME, 'v1.0-test', f'{name}.json')) as f:
        return {r['token']: r for r in json.load(f)}


def _matrix(record):
    out = np.eye(4)
    out[:3, :3] = Quaternion(record['rotation']).rotation_matrix
    out[:3, 3] = record['translation']
    return out


def test_info_and_gt_files(converted):
    out, summary, frame = converted
    # scene-0061 is one of the 8 mini_train scenes; mini_val has none here
    assert set(summary) == {'train'}
    assert summary['train']['scenes'] == summary['train']['frames'] == 1
    assert summary['train']['missing'] == 7
    check_frame(frame, 'infos/train.json')  # the one schema of entries
    assert frame['token'] == f'{SCENE}/000' and frame['scene'] == SCENE
    assert set(frame) == {'token', 'scene', 'frame_index', 'timestamp',
                          'ego2global', 'cams', 'neighbours'}
    assert frame['neighbours'] == {'-2.0': None, '2.0': None}
    assert frame['timestamp'] == pytest.approx(1532402927.647951)
    assert [c['name'] for c in frame['cams']] == list(CAMERAS)
    cam = frame['cams'][0]
    assert (cam['width'], cam['height']) == (1600, 900)
    assert cam['image'] == f'train/{SCENE}/000/CAM_FRONT.jpg'
    image = osp.join(out, cam['image'])
    assert osp.islink(image) and cv2.imread(image).shape == (900, 1600, 3)
    assert np.allclose(cam['K'][0], [1266.417203046554, 0.0,
                                     816.2670197447984])
    gt = load_map_json(osp.join(out, 'gt', 'train.json'))
    sample = gt.samples[frame['token']]
    counts = np.bincount(sample.labels, minlength=3)
    assert counts[0] == 3  # the synthetic dividers, inside the range
    assert counts[1] == 2  # two overlapping crossings merged, one apart
    assert counts[2] >= 2  # the curbs on both sides
    points = np.concatenate(sample.polylines)
    assert (points[:, :2].min(0) >= np.array(PC_RANGE[:2]) - 1e-6).all()
    assert (points[:, :2].max(0) <= np.array(PC_RANGE[3:5]) + 1e-6).all()
    for label, line in zip(sample.labels, sample.polylines):
        steps = np.linalg.norm(np.diff(line[:, :2], axis=0), axis=1)
        assert steps.max() <= 1.0 + 1e-6  # densified
        if label == 1:  # whole crossings: closed, counter-clockwise
            assert np.allclose(line[0], line[-1])
            assert shapely.LinearRing(line[:, :2]).is_ccw
    with open(osp.join(out, 'meta.json')) as f:
        meta = json.load(f)
    assert meta['version'] == 'v1.0-mini'
    assert meta['settings']['pc_range'] == list(PC_RANGE)
    # the LiDAR's ground plane runs under the ego origin (rear axle, on
    # the ground)
    assert abs(meta['ego_height']) < 0.1
    assert (cam['label_width'], cam['label_height']) == (1600, 900)
    assert cam['label_K'] == cam['K']


def test_cameras_are_motion_compensated(converted):
    _, _, frame = converted
    data = {r['calibrated_sensor_token']: r
            for r in _table('sample_data').values()}
    calib, poses = _table('calibrated_sensor'), _table('ego_pose')
    global2ego = np.linalg.inv(_matrix(poses[LIDAR_POSE]))
    assert np.allclose(frame['ego2global'], _matrix(poses[LIDAR_POSE]))
    for cam in frame['cams']:
        record = next(d for d in data.values()
                      if f'__{cam["name"]}__' in d['filename'])
        expected = (global2ego @ _matrix(poses[record['ego_pose_token']]) @
                    _matrix(calib[record['calibrated_sensor_token']]))
        assert np.allclose(cam['cam2ego'], expected, atol=1e-9)
    # the front camera looks forward; the ego moved ~0.33 m between its
    # shutter and the LiDAR keyframe 35 ms later
    front = np.array(frame['cams'][0]['cam2ego'])
    assert front[0, 2] > 0.99
    assert abs(front[0, 3] - 1.70079118954) > 0.2


def test_lidar_heights(converted):
    """The GT heights lie on the surface the LiDAR sees, near z = 0 of the
    ego frame (its origin is on the ground under the rear axle)."""
    out, summary, frame = converted
    # the raw sweep: the road near the car is 1.80 m below the LIDAR_TOP
    # sensor, mounted 1.84 m above the ego origin
    points = load_sweep(LIDAR_FILE)
    ring = np.hypot(points[:, 0], points[:, 1])
    road = points[(ring > 3) & (ring < 8) & (points[:, 2] < -1.5), 2]
    assert -1.86 < np.median(road) < -1.76
    sources = summary['train']['height_sources']
    assert sources['lidar'] / sum(sources.values()) > 0.5
    assert sources['plane'] == sources['flat'] == 0
    gt = load_map_json(osp.join(out, 'gt', 'train.json'))
    vertices = np.concatenate(gt.samples[frame['token']].polylines)
    assert abs(np.median(vertices[:, 2])) < 0.1
    assert np.abs(vertices[:, 2]).max() < 0.8  # the right side dips 0.5 m
    # where the sweep has returns near a vertex, one is mostly at its
    # height (measured: 81 % within 0.1 m; occluded ground, e.g. behind
    # barriers, leaves only higher returns near some)
    calib = next(c for c in _table('calibrated_sensor').values()
                 if c['camera_intrinsic'] == [])
    ego = points @ _matrix(calib)[:3, :3].T + _matrix(calib)[:3, 3]
    tree = cKDTree(ego[:, :2])
    gaps = [np.abs(ego[i, 2] - v[2]).min()
            for v, i in zip(vertices, tree.query_ball_point(vertices[:, :2],
                                                            0.5))
            if len(i) >= 3]
    assert len(gaps) > 100
    assert np.median(gaps) < 0.05
    assert np.mean(np.array(gaps) < 0.1) > 0.75, np.percentile(gaps, 90)


def _ground_grid(frame, drivable, vertices):
    """Ego-frame points of a 5 cm grid over the range, each at the height
    of the nearest GT vertex (the heights are checked against the returns
    in test_lidar_heights; here the XY chain and the projection are), and
    whether each is in the real drivable area."""
    x, y = np.meshgrid(np.arange(-30, 30, 0.05), np.arange(-15, 15, 0.05))
    ego = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    ego[:, 2] = vertices[cKDTree(vertices[:, :2]).query(ego[:, :2])[1], 2]
    pose = np.array(frame['ego2global'])
    world = ego[:, :2] @ pose[:2, :2].T + pose[:2, 3]
    return ego, shapely.contains_xy(drivable, world[:, 0], world[:, 1])


def test_boundaries_land_on_the_drivable_area_edge(converted,
                                                   nuscenes_root):
    out, _, frame = converted
    sample = load_map_json(osp.join(out, 'gt', 'train.json')).samples[
        frame['token']]
    vertices = np.concatenate([p for p, label in zip(sample.polylines,
                                                     sample.labels)
                               if label == 2])
    # in BEV the boundaries lie on the real drivable area's edge
    pose = np.array(frame['ego2global'])
    world = vertices[:, :2] @ pose[:2, :2].T + pose[:2, 3]
    edge_line = nuscenes_root['drivable'].boundary
    assert shapely.distance(edge_line, shapely.points(world)).max() < 0.02
    ego, inside = _ground_grid(frame, nuscenes_root['drivable'], vertices)
    on_edge, total = [], 0
    for cam in frame['cams']:
        semantic = cv2.imread(osp.join(out, cam['semantic']), -1)
        road, off_road = drivable_masks(ego, inside, cam)
        # judged where the grid 2 m inside the range's border projects
        # (near the cameras its 5 cm steps leave holes wider than the
        # 7 x 7 dilation; the labels also show elements beyond the range,
        # whose heights the grid does not know)
        inner = (np.abs(ego[:, 0]) < 28) & (np.abs(ego[:, 1]) < 13)
        seen = np.logical_or(*drivable_masks(ego[inner], inside[inner], cam))
        boundary = (semantic == 2) & seen
        if boundary.sum() < 3000:
            continue
        edge = road & off_road
        # the boundary labels lie on the projected edge of the road ...
        on_edge.append(edge[boundary].mean())
        total += boundary.sum()
        assert on_edge[-1] > 0.6, (cam['name'], on_edge)
        # ... which is a small part of the image
        assert edge.mean() < 0.05
    # measured: 0.99 CAM_FRONT, 0.98 CAM_BACK, 0.91 and 0.85 on the right
    # (a narrow island: two boundaries 1 to 2 m apart), 0.70 CAM_FRONT_LEFT
    assert len(on_edge) >= 4 and np.mean(on_edge) > 0.85, on_edge


def test_boundaries_lie_on_visible_curbs(converted):
    """The real images have a strong edge (the curb) under the projected
    boundaries, far more often than on the rest of the road surface."""
    out, _, frame = converted
    ratios = []
    for cam in frame['cams']:
        semantic = cv2.imread(osp.join(out, cam['semantic']), -1)
        boundary = semantic == 2
        if boundary.sum() < 500:
            continue
        gray = cv2.imread(osp.join(out, cam['image']), cv2.IMREAD_GRAYSCALE)
        gray = cv2.GaussianBlur(gray.astype(np.float32), (5, 5), 1.5)
        gradient = np.hypot(cv2.Sobel(gray, cv2.CV_32F, 1, 0),
                            cv2.Sobel(gray, cv2.CV_32F, 0, 1))
        # the strongest gradient within 4 px of each label pixel
        near = cv2.dilate(gradient, np.ones((9, 9), np.uint8))
        lower = np.zeros_like(boundary)
        lower[cam['height'] // 2:] = True
        ratios.append(np.median(near[boundary]) /
                      np.median(near[lower & ~boundary]))
    assert len(ratios) >= 4
    # measured: 5.5 CAM_FRONT, 3.6 CAM_BACK, 3.0 and 2.1 on the left, 1.2
    # and 0.4 on the right (barriers and an island texture the whole road)
    assert np.median(ratios) > 1.5, ratios


def test_instance_ids_are_consistent(converted):
    out, _, frame = converted
    owner = {}
    for cam in frame['cams']:
        semantic = cv2.imread(osp.join(out, cam['semantic']), -1)
        instance = cv2.imread(osp.join(out, cam['instance']), -1)
        assert semantic.dtype == np.uint8 and instance.dtype == np.uint16
        assert semantic.shape == (900, 1600)
        assert ((semantic == 255) == (instance == 0)).all()
        for i, c in set(zip(instance[instance > 0].tolist(),
                            semantic[instance > 0].tolist())):
            assert owner.setdefault(i, c) == c
    assert set(owner.values()) == {0, 1, 2}


def test_resuming_and_settings(nuscenes_root, converted):
    out, _, _ = converted
    part = osp.join(out, 'train', SCENE, 'frames.json')
    before = os.stat(part).st_mtime_ns
    convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                     NuScenesSettings(), progress=False)  # finished
    assert os.stat(part).st_mtime_ns == before
    with open(part) as f:
        info = json.load(f)
    assert info['location'] == 'singapore-onenorth'
    assert info['sample_tokens'] == ['ca9a282c9e77460f8360f564131a8af5']
    with pytest.raises(ValueError, match='other world settings'):
        convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                         NuScenesSettings(lidar_sweeps=1), progress=False)


def test_split_file(nuscenes_root, tmp_path):
    split_file = str(tmp_path / 'split.json')
    with open(split_file, 'w') as f:  # scene-0061 is val in Lilja et al.
        json.dump({'val_geo': [SCENE, 'scene-0002'], 'train_geo':
                   ['scene-0001']}, f)
    out = str(tmp_path / 'out')
    summary = convert_nuscenes(
        nuscenes_root['root'], 'v1.0-mini', out,
        NuScenesSettings(images=False, image_scale=0.1), split_file,
        progress=False)
    assert summary['val_geo']['scenes'] == 1
    assert summary['val_geo']['missing'] == 1 and 'train_geo' not in summary
    assert osp.isfile(osp.join(out, 'infos', 'val_geo.json'))
    assert osp.isfile(osp.join(out, 'gt', 'val_geo.json'))
    with pytest.raises(ValueError, match='none of its 1 scenes'):
        convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                         NuScenesSettings(images=False, image_scale=0.1),
                         split_file, ['train_geo'], progress=False)
    with open(split_file, 'w') as f:
        f.write('{"val": ["scene-0061"')
    with pytest.raises(ValueError,
                       match='split file.*not valid JSON') as info:
        convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                         NuScenesSettings(), split_file)
    assert split_file in str(info.value)
