"""The Argoverse 2 replay renders a real log's map, ground height, poses and
calibration (fixture: tests/data/av2, a real Pittsburgh log without
images)."""
import os.path as osp
import shutil

import numpy as np
import pytest

pytest.importorskip('av2')

from projects.maprf.datasets import BaseMapDataset  # noqa: E402
from projects.maprf.datasets.synthetic import WorldSettings  # noqa: E402
from projects.maprf.datasets.synthetic.av2_replay import (  # noqa: E402
    create_replay, load_av2_log)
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


def test_zebras_are_painted():
    import shapely
    world, _, _, _ = load_av2_log(LOG, SETTINGS)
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
    with pytest.raises(ValueError, match='cannot read the log') as info:
        load_av2_log(broken, SETTINGS)
    assert broken in str(info.value)
