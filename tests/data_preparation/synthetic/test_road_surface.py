import numpy as np

from projects.maprf.data_preparation.synthetic.road_surface import (
    RAMP, SHOULDER, RoadProfile, RoadSurface)
from projects.maprf.data_preparation.synthetic.terrain import random_terrain
from projects.maprf.data_preparation.synthetic.trajectory import poses_along

#: A straight road along x through the origin, 6 m either side.
LINE = np.stack([np.arange(-100, 100.5, 0.5), np.zeros(401)], 1)
FLAT = random_terrain(np.random.default_rng(0), 'flat')


def test_a_crowned_road_is_higher_on_its_centre_line():
    surface = RoadSurface(FLAT, [RoadProfile(LINE, 6.0, crown=0.12)])
    y = np.array([-6.0, -3.0, 0.0, 3.0, 6.0, 8.0])
    z = surface(np.zeros_like(y), y)
    np.testing.assert_allclose(z[2] - z[[0, 4]], 0.12)  # the set amount
    assert z[2] > z[1] > z[0] and z[1] == z[3]
    np.testing.assert_allclose(z[[0, 4, 5]], 0.0, atol=1e-12)


def test_a_cross_slope_puts_the_edges_at_different_heights():
    surface = RoadSurface(FLAT, [RoadProfile(LINE, 6.0, cross_slope=0.03)])
    z = surface(np.zeros(5), np.array([-6.0, 0.0, 6.0, 6 + SHOULDER,
                                       6 + SHOULDER + RAMP + 1]))
    np.testing.assert_allclose(z[:4], [-0.18, 0.0, 0.18, 0.18])
    assert z[4] == 0.0  # faded out away from the road


def test_a_profile_fades_in_from_its_start_and_stays_smooth():
    profile = RoadProfile(LINE, 6.0, crown=0.1, cross_slope=-0.02,
                          start=100.0)  # station 100: x = 0
    x, y = np.meshgrid(np.arange(-20, 40, 0.1), np.arange(-30, 30, 0.1))
    z = profile(x, y)
    assert np.abs(z[x < 0]).max() == 0.0
    np.testing.assert_allclose(z[(x > RAMP) & (y == 0)], 0.1)
    gy, gx = np.gradient(z, 0.1)
    assert np.hypot(gx, gy).max() < 0.05  # no steps, road-like slopes


def test_the_ego_rolls_with_its_lane():
    # right lane of a crowned road, 2 m right of the centre line: the lane
    # falls to the right by the crown's slope there
    profile = RoadProfile(LINE, 6.0, crown=0.15)
    surface = RoadSurface(FLAT, [profile])
    path = np.stack([np.arange(-50, 50, 0.25), np.full(400, -2.0)], 1)
    times = np.arange(20) / 10.0
    poses = poses_along(path, times, np.full(20, 8.0), surface)
    lane_slope = (surface(0.0, -1.2) - surface(0.0, -2.8)) / 1.6
    roll = poses[:, 2, 1]  # the lateral axis' rise
    assert lane_slope > 0.01
    np.testing.assert_allclose(roll, lane_slope / np.hypot(1, lane_slope),
                               atol=1e-9)
    np.testing.assert_allclose(poses[:, 2, 3], surface(0.0, -2.0))
