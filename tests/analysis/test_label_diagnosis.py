"""The label diagnosis's distances: to the nearest polyline, per 2D
instance against the frame's GT of its class, and per ray against the true
surface."""
import numpy as np

from projects.maprf.analysis.label_diagnosis import (band_means,
                                                     distance_to_polylines,
                                                     instance_lift_errors,
                                                     offset_residuals,
                                                     ray_lift_errors)
from projects.maprf.structures import MapJSONSample

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def test_distance_to_polylines():
    lines = [np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]),
             np.array([[0.0, 5.0, 1.0], [0.0, 9.0, 1.0], [4.0, 9.0, 1.0]])]
    points = np.array([[5.0, -2.0, 0.0],   # beside the first segment
                       [-3.0, 4.0, 0.0],   # nearest: the second line's start
                       [2.0, 9.0, 1.0],    # on the second line
                       [0.0, 2.5, 0.5]])   # between the two
    np.testing.assert_allclose(distance_to_polylines(points, lines),
                               [2.0, np.sqrt(11.0), 0.0, np.sqrt(6.5)])
    # BEV: the polylines' z is left out
    np.testing.assert_allclose(
        distance_to_polylines(points[:, :2], lines)[3], 2.5)
    assert np.isinf(distance_to_polylines(points, [])).all()


def test_instance_lift_errors_per_instance_and_class():
    gt = MapJSONSample('s/0', [0, 2], [
        np.array([[-20.0, 0.0, 0.0], [20.0, 0.0, 0.0]]),
        np.array([[-20.0, 10.0, 0.0], [20.0, 10.0, 0.0]])])
    x = np.linspace(-25, 25, 51)  # partly beyond the range: left out
    on = np.stack([x, np.zeros_like(x), np.zeros_like(x)], 1)
    shifted = on + [0.0, 2.0, 0.0]
    boundary = on + [0.0, 10.0, 0.5]
    crossing = on[:5]  # the frame has no GT crossing
    points = np.concatenate([on, shifted, boundary, crossing])
    instances = np.repeat([1, 2, 3, 4], [51, 51, 51, 5])
    classes = np.repeat([0, 0, 2, 1], [51, 51, 51, 5])
    errors = instance_lift_errors(points, classes, instances, gt, PC_RANGE)
    np.testing.assert_allclose(errors['divider'], [0.0, 2.0])
    np.testing.assert_allclose(errors['boundary'], [0.5])
    assert np.isinf(errors['ped_crossing']).all()
    bev = instance_lift_errors(points, classes, instances, gt, PC_RANGE, 2)
    np.testing.assert_allclose(bev['boundary'], [0.0])


def test_ray_lift_errors_pair_the_rays_inside_the_range():
    true = np.array([[10.0, 2.0, 0.0], [10.0, 2.0, 0.0], [40.0, 0.0, 0.0],
                     [5.0, -3.0, 0.2]])
    lifted = true + np.array([[3.0, 4.0, 0.5], [0.0, 0.0, 0.0],
                              [0.0, 0.0, 0.0], [0.0, 0.0, -0.1]])
    valid = np.array([True, False, True, True])
    rows, height, sideways = ray_lift_errors(lifted, true, valid, PC_RANGE)
    # the second ray misses a surface, the third lies beyond x_max
    assert rows.tolist() == [0, 3]
    np.testing.assert_allclose(height, [0.5, -0.1])
    np.testing.assert_allclose(sideways, [5.0, 0.0])


def test_offset_residuals_remove_one_median_per_group():
    values = np.array([1.0, 1.2, 0.8, 5.0, -2.0, -2.0, 7.0])
    groups = np.array([3, 3, 3, 9, 1, 1, 9])
    np.testing.assert_allclose(offset_residuals(values, groups),
                               [0.0, 0.2, -0.2, -1.0, 0.0, 0.0, 1.0])
    assert offset_residuals(np.zeros(0), np.zeros(0, int)).shape == (0,)


def test_band_means_split_by_position():
    """Each band's mean of its own values only; an empty band is None; the
    edges are half open (a value on an edge belongs to the band above)."""
    values = np.array([1.0, 3.0, -2.0, 10.0, 5.0])
    positions = np.array([-6.0, -5.0, 0.0, 4.0, 9.0])
    edges = (-np.inf, -4.0, 0.0, 4.0, np.inf)
    assert band_means(values, positions, edges) == [2.0, None, -2.0, 7.5]
