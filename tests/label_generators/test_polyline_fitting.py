"""Polyline fitting: ordering, rectangles, grouping, clipping."""
import numpy as np

from projects.maprf.label_generators import (fit_instances, fit_rectangle,
                                             order_open, voxel_centres)

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def test_order_open_recovers_a_shuffled_curve():
    t = np.linspace(0, np.pi, 60)
    curve = np.stack([10 * np.cos(t), 10 * np.sin(t), 0.1 * t], 1)
    rng = np.random.default_rng(0)
    ordered = order_open(curve[rng.permutation(len(curve))])
    if ordered[0, 0] < 0:
        ordered = ordered[::-1]
    np.testing.assert_allclose(ordered, curve)


def test_order_open_drops_side_branches():
    main = np.stack([np.arange(20.0), np.zeros(20)], 1)
    branch = np.array([[10.0, 0.6]])  # a stray point beside the line
    ordered = order_open(np.concatenate([main, branch]))
    assert len(ordered) == 20
    assert np.ptp(ordered[:, 0]) == 19


def test_fit_rectangle_of_a_rotated_box():
    rng = np.random.default_rng(1)
    local = rng.uniform([-4, -1.5], [4, 1.5], size=(400, 2))
    angle = 0.4
    rot = np.array([[np.cos(angle), -np.sin(angle)],
                    [np.sin(angle), np.cos(angle)]])
    xy = local @ rot.T + [12, -3]
    z = 0.5 + 0.05 * xy[:, 0]
    ring = fit_rectangle(np.column_stack([xy, z]))
    assert ring.shape == (5, 3)
    np.testing.assert_allclose(ring[0], ring[-1])
    sides = np.linalg.norm(np.diff(ring[:, :2], axis=0), axis=1)
    np.testing.assert_allclose(sorted(sides)[::2], [3, 8], atol=0.15)
    np.testing.assert_allclose(ring[:, 2], 0.5 + 0.05 * ring[:, 0],
                               atol=1e-9)
    x, y = ring[:-1, 0], ring[:-1, 1]
    area = 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1))
    assert area > 0  # counter-clockwise


def test_voxel_centres_average_each_cell():
    points = np.array([[0.1, 0.1, 1.0], [0.3, 0.2, 3.0], [1.2, 0.1, 5.0]])
    centres = voxel_centres(points, 0.5)
    assert sorted(map(tuple, centres.round(3))) == [(0.2, 0.15, 2.0),
                                                    (1.2, 0.1, 5.0)]


def test_fit_instances_groups_clips_and_resamples():
    x = np.linspace(-40, 40, 400)  # runs past the range at both ends
    line = np.stack([x, np.full_like(x, 2.0), np.zeros_like(x)], 1)
    rng = np.random.default_rng(2)
    box = rng.uniform([8, -6, 0], [11, 6, 0], size=(300, 3))
    few = np.array([[0.0, -10.0, 0.0], [0.1, -10.0, 0.0]])  # too few
    points = np.concatenate([line, box, few])
    instance = np.repeat([3, 7, 9], [len(line), len(box), len(few)])
    label = np.repeat([0, 1, 2], [len(line), len(box), len(few)])
    label[0] = 2  # a stray class vote does not change the majority
    elements = fit_instances(points, instance, label, PC_RANGE, 20)
    assert elements.labels.tolist() == [0, 1]
    assert elements.points.shape == (2, 20, 3)
    divider, crossing = elements.points
    assert np.abs(divider[:, 0]).max() <= 30 + 1e-9
    assert np.ptp(divider[:, 0]) > 59
    np.testing.assert_allclose(divider[:, 1], 2.0, atol=1e-6)
    np.testing.assert_allclose(crossing[0], crossing[-1])


def test_fit_instances_without_points():
    elements = fit_instances(np.zeros((0, 3)), np.zeros(0, int),
                             np.zeros(0, int), PC_RANGE, 20)
    assert len(elements) == 0 and elements.points.shape[1:] == (20, 3)
