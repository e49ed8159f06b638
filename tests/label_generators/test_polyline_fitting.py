"""Polyline fitting: ordering, splitting, polygons, grouping, clipping."""
import numpy as np

from projects.maprf.label_generators import (fit_instances, fit_polygon,
                                             fit_rectangle, order_open,
                                             split_curves, voxel_centres)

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
    assert area < 0  # clockwise, as the GT's rings


def _signed_area(ring):
    x, y = ring[:-1, 0], ring[:-1, 1]
    return 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1))


def _fill(corners, rng, count=3000):
    """Points spread uniformly over a convex polygon (rejection)."""
    lo, hi = corners.min(0), corners.max(0)
    xy = rng.uniform(lo, hi, size=(count * 4, 2))
    inside = np.ones(len(xy), bool)
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        edge, rel = b - a, xy - a
        inside &= edge[0] * rel[:, 1] - edge[1] * rel[:, 0] >= 0
    return xy[inside][:count]


def test_fit_polygon_keeps_a_large_skewed_crossing():
    # a crossing spanning a road at a junction: 4 m wide, 24 m long, its
    # ends cut obliquely (as on the Argoverse 2 log adcf7d18)
    corners = np.array([[20.4, -5.6], [24.6, -8.6], [24.4, 15.0],
                        [20.6, 14.1]])
    xy = _fill(corners, np.random.default_rng(3))
    xy = xy[np.abs(xy[:, 1] - 4.0) > 3.0]  # a car hides its middle
    ring = fit_polygon(np.column_stack([xy, 0.1 * xy[:, 1]]))
    assert len(ring) == 5 and _signed_area(ring) < 0
    np.testing.assert_allclose(ring[0], ring[-1])
    for corner in corners:
        assert np.linalg.norm(ring[:-1, :2] - corner, axis=1).min() < 0.3
    np.testing.assert_allclose(ring[:, 2], 0.1 * ring[:, 1], atol=1e-9)


def test_fit_polygon_keeps_a_pentagon_and_drops_noise_corners():
    corners = np.array([[0.0, 0.0], [10.0, 0.0], [12.0, 6.0], [5.0, 10.0],
                        [-2.0, 6.0]])
    rng = np.random.default_rng(4)
    xy = _fill(corners, rng) + rng.normal(0, 0.05, (3000, 2))
    ring = fit_polygon(np.column_stack([xy, np.zeros(len(xy))]))
    assert len(ring) == 6
    square = _fill(np.array([[0.0, 0], [3, 0], [3, 3], [0, 3]]), rng)
    assert len(fit_polygon(np.column_stack([square, np.zeros(len(square))
                                            ]))) == 5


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
    assert elements.instances.tolist() == [3, 7]  # what each labels
    assert elements.points.shape == (2, 20, 3)
    divider, crossing = elements.points
    assert np.abs(divider[:, 0]).max() <= 30 + 1e-9
    assert np.ptp(divider[:, 0]) > 59
    np.testing.assert_allclose(divider[:, 1], 2.0, atol=1e-6)
    np.testing.assert_allclose(crossing[0], crossing[-1])


def test_split_curves_cuts_at_gaps_only():
    x = np.arange(0.0, 20.0, 0.5)
    left = np.stack([x, np.full_like(x, 7.0)], 1)  # one ring id, both
    right = np.stack([x, np.full_like(x, -7.0)], 1)  # edges of a road
    y = np.arange(-15.0, -7.0, 0.5)
    corner = np.stack([np.full_like(y, 20.0), y], 1)  # the right one turns
    occluded = right[(right[:, 0] < 4) | (right[:, 0] > 12)]  # 8.5 m gap
    curves = list(split_curves(np.concatenate([left, occluded, corner])))
    spans = sorted((round(np.ptp(c[:, 0]), 1), round(np.ptp(c[:, 1]), 1))
                   for c in curves)
    assert spans == [(19.5, 0.0), (20.0, 8.0)]
    assert len(list(split_curves(left, max_gap=0.4))) == 0  # all too short


def test_split_curves_cuts_jumps_across_a_road():
    # a narrow road's two edges 7 m apart (closer than max_gap): the tree's
    # link between them leaves both lines at a right angle, so it is cut
    x = np.arange(0.0, 30.0, 0.5)
    edges = np.concatenate([np.stack([x, np.full_like(x, 3.5)], 1),
                            np.stack([x, np.full_like(x, -3.5)], 1)])
    curves = list(split_curves(edges))
    assert len(curves) == 2
    assert sorted(np.ptp(c[:, 0]) for c in curves) == [29.5, 29.5]
    assert all(np.ptp(c[:, 1]) == 0 for c in curves)
    assert len(list(split_curves(edges, min_jump=100.0))) == 1


def test_fit_instances_splits_a_ring_leaving_and_reentering_the_range():
    # the boundary ring of a road (one instance id): its two edges at
    # y = +-8 run through the range, its turns lie far beyond x = +-30; the
    # GT's clipping makes two pieces of it, and so does the fitting
    x = np.arange(-45.0, 45.0, 0.2)
    t = np.linspace(-np.pi / 2, np.pi / 2, 200)
    turn = np.stack([45 + 8 * np.cos(t), 8 * np.sin(t)], 1)
    ring = np.concatenate([np.stack([x, np.full_like(x, -8.0)], 1), turn,
                           np.stack([x[::-1], np.full_like(x, 8.0)], 1),
                           -turn])
    points = np.column_stack([ring, np.zeros(len(ring))])
    elements = fit_instances(points, np.ones(len(ring), int),
                             np.full(len(ring), 2), PC_RANGE, 20)
    assert elements.labels.tolist() == [2, 2]
    assert elements.instances.tolist() == [1, 1]  # both pieces: the ring
    np.testing.assert_allclose(np.abs(elements.points[:, :, 1]), 8.0,
                               atol=1e-6)
    np.testing.assert_allclose(np.ptp(elements.points[:, :, 0], axis=1),
                               60.0, atol=1e-6)


def test_fit_instances_keeps_a_medians_lines_apart():
    # two dividers and a boundary within a metre of each other
    x = np.linspace(-20, 20, 300)
    points = np.concatenate([np.stack([x, np.full_like(x, y),
                                       np.zeros_like(x)], 1)
                             for y in (0.0, 0.4, 0.8)])
    instance = np.repeat([1, 2, 3], len(x))
    label = np.repeat([0, 2, 0], len(x))
    elements = fit_instances(points, instance, label, PC_RANGE, 20)
    assert elements.labels.tolist() == [0, 2, 0]
    np.testing.assert_allclose(elements.points[:, :, 1].mean(1),
                               [0.0, 0.4, 0.8], atol=0.05)


def test_fit_instances_without_points():
    elements = fit_instances(np.zeros((0, 3)), np.zeros(0, int),
                             np.zeros(0, int), PC_RANGE, 20)
    assert len(elements) == 0 and elements.points.shape[1:] == (20, 3)
