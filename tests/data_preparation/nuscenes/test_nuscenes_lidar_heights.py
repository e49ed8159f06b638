"""Vertex heights from LiDAR returns on a synthetic tilted road with a
parked car, a curb and a wall: ground percentile near the returns, the
plane offset interpolated along a polyline where there are none, the
plane (or z = 0) without any; and the real sweep's ground."""
import os.path as osp

import numpy as np
from nuscenes_layout import KEYFRAME

from projects.maprf.data_preparation.nuscenes import (SOURCES, GroundHeights,
                                                      fit_ground_plane,
                                                      load_sweep)
from projects.maprf.structures import densify_polyline


def _road(rng):
    """Returns (ego frame) of a road tilted 2 % along x with a 0.15 m
    curb at y > 6, a parked car and a wall, and none for x in [5, 15]."""
    xy = rng.uniform([-30, -15], [30, 15], (40000, 2))
    xy = xy[(xy[:, 0] < 5) | (xy[:, 0] > 15)]
    z = 0.02 * xy[:, 0] - 0.1 + rng.normal(0, 0.02, len(xy))
    z[xy[:, 1] > 6] += 0.15
    car = rng.uniform([-10, -4, 0.3], [-6, -2, 1.5], (3000, 3))
    wall = rng.uniform([-30, 12, 0], [30, 12.2, 4], (3000, 3))
    return np.concatenate([np.column_stack([xy, z]), car, wall])


def test_plane_fit_ignores_cars_and_walls():
    plane = fit_ground_plane(_road(np.random.default_rng(0)))
    # the curb (30 % of the cells, 0.15 m up) tilts it a little in y
    assert abs(plane[0] - 0.02) < 0.005 and abs(plane[1]) < 0.01
    assert abs(plane[2] + 0.1) < 0.05
    assert fit_ground_plane(np.zeros((2, 3))) is None


def test_vertex_heights():
    ground = GroundHeights(_road(np.random.default_rng(1)))
    # on the road, next to the car, on the curb's foot
    line = np.array([[-20, 0, 9], [-8, -3, 9], [0, 6, 9]], float)
    out, source = ground.polyline(line)
    assert (source == SOURCES.index('lidar')).all()
    assert np.allclose(out[:, 2], 0.02 * line[:, 0] - 0.1, atol=0.05)
    assert np.allclose(out[:, :2], line[:, :2])
    # across the gap without returns: the plane offset is interpolated
    line = np.array([[0, -5, 0], [10, -5, 0], [20, -5, 0]], float)
    out, source = ground.polyline(line)
    assert source.tolist() == [0, 1, 0]
    assert abs(out[1, 2] - (0.02 * 10 - 0.1)) < 0.05
    # a closed ring half over the gap stays closed
    ring = densify_polyline(np.array(
        [[8, -8, 0], [2, -8, 0], [2, -2, 0], [8, -2, 0], [8, -8, 0]],
        float), 1.0)
    out, source = ground.polyline(ring)
    assert (source == 0).any() and (source == 1).any()
    assert np.allclose(out[0], out[-1])
    # a polyline without returns takes the plane
    line = np.array([[6, 0, 0], [14, 0, 0]], float)
    out, source = ground.polyline(line)
    assert (source == SOURCES.index('plane')).all()
    assert np.allclose(out[:, 2], 0.02 * line[:, 0] - 0.1, atol=0.03)


def test_no_returns_give_the_ego_ground():
    out, source = GroundHeights(np.zeros((0, 3))).polyline(
        np.array([[1.0, 2.0, 5.0], [3.0, 2.0, 5.0]]))
    assert (out[:, 2] == 0).all()
    assert (source == SOURCES.index('flat')).all()


def test_real_sweep_ground():
    """scene-0061's keyframe sweep in its LiDAR frame: the road lies about
    1.84 m below the sensor (its mounting height above the ego origin)."""
    path = osp.join(KEYFRAME, 'original', 'LIDAR_TOP', 'n015-2018-07-24-'
                    '11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin')
    points = load_sweep(path)
    assert points.shape == (34688, 3)
    plane = fit_ground_plane(points[np.hypot(*points[:, :2].T) < 20])
    assert -1.95 < plane[2] < -1.75
    assert np.abs(plane[:2]).max() < 0.03


def test_hidden_ground_is_capped_at_the_local_ground():
    """Behind a barrier the returns near a vertex lie on its face; the
    height stays near the ground seen around it (0.1 m above it at most,
    plus the plane fit's error), not on the face (0.3 to 0.9 m)."""
    rng = np.random.default_rng(2)
    ground = rng.uniform([-20, -20], [20, 2], (20000, 2))
    face = rng.uniform([-20, 2.0, 0.3], [20, 2.2, 0.9], (8000, 3))
    points = np.concatenate([np.column_stack([ground, np.zeros(20000)]),
                             face])
    out, source = GroundHeights(points).polyline(
        np.array([[-5.0, 2.8, 0.0], [5.0, 2.8, 0.0]]))
    assert (source == SOURCES.index('lidar')).all()
    assert (out[:, 2] < 0.15).all() and (out[:, 2] > -0.05).all()  # 0.11
