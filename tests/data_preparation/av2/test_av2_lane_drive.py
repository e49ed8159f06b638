"""A drive through a real map's lanes for logs without ego poses (fixture:
tests/data/av2, a Miami map without poses and a Pittsburgh log with)."""
import os
import os.path as osp
import shutil
from types import SimpleNamespace

import numpy as np
import pytest
import shapely

pytest.importorskip('av2')

from projects.maprf.data_preparation.av2 import (  # noqa: E402
    ego_height, load_av2_log, read_ground_height, read_poses, read_vector_map,
    write_replay_log)
from projects.maprf.data_preparation.av2.lane_drive import (  # noqa: E402
    drive_poses, lane_route)
from projects.maprf.data_preparation.synthetic import (  # noqa: E402
    WorldSettings)

DATA = osp.join(osp.dirname(__file__), '..', '..', 'data', 'av2')
MIAMI = osp.join(DATA, '02a00399-3857-444e-8db3-a8f58489c394')
PITTSBURGH = osp.join(DATA, '7fab2350-7eaf-3b7e-a39d-6937a4c1bede')


def test_the_drive_follows_the_lanes_on_the_ground():
    avm, ground = read_vector_map(MIAMI), read_ground_height(MIAMI)
    stamps, poses = drive_poses(avm, ground, speed=5.0, duration=16.0)
    assert len(poses) == 160 and np.all(np.diff(stamps) == 100_000_000)
    R = poses[:, :3, :3]
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(R), 1.0)
    step = np.diff(poses[:, :3, 3], axis=0)
    assert np.allclose(np.linalg.norm(step[:, :2], axis=1), 0.5, atol=0.02)
    forward = R[:-1, :, 0]  # the ego's x axis points where it drives
    assert (np.einsum('ti,ti->t', forward[:, :2], step[:, :2]) /
            np.linalg.norm(step[:, :2], axis=1) > 0.95).all()
    assert ego_height(poses, ground) == pytest.approx(0.32, abs=0.005)
    lanes = shapely.union_all([
        shapely.Polygon(lane.polygon_boundary[:, :2])
        for lane in avm.vector_lane_segments.values()]).buffer(0.05)
    assert all(lanes.contains(shapely.Point(p)) for p in poses[:, :2, 3])
    route = lane_route(avm, 80.0)
    for a, b in zip(route, route[1:]):  # lane to successor
        assert b in avm.vector_lane_segments[a].successors


def test_a_map_too_small_to_drive_is_refused():
    lane = SimpleNamespace(successors=[])
    avm = SimpleNamespace(
        vector_lane_segments={7: lane},
        get_lane_segment_centerline=lambda i: np.array([[0.0, 0, 0],
                                                        [4.0, 0, 0]]))
    with pytest.raises(ValueError, match='4.0 m'):
        drive_poses(avm, lambda x, y: np.zeros_like(x))


def test_a_log_without_poses_is_replayed_and_written_with_them(tmp_path):
    log = str(tmp_path / osp.basename(PITTSBURGH))
    shutil.copytree(PITTSBURGH, log)
    os.remove(osp.join(log, 'city_SE3_egovehicle.feather'))
    settings = WorldSettings(rig='av2', image_scale=0.02)
    replay = load_av2_log(log, settings)
    assert len(replay.ego2global) == 160
    start = min(int(f[:-8]) for f in os.listdir(
        osp.join(log, 'sensors', 'lidar')))
    assert replay.timestamps_ns[0] == start  # the log's first sweep
    folder = write_replay_log(log, str(tmp_path / 'av2'), 'val', settings)
    stamps, poses = read_poses(folder)  # the converter reads these
    assert np.array_equal(stamps, replay.timestamps_ns)
    assert np.allclose(poses, replay.ego2global, atol=1e-6)
