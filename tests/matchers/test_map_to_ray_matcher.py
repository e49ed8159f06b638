"""Map-to-Ray Matching on constructed cases: exact predictions cost nothing
in any equivalent order, an offset costs itself, the class decides between
equal geometries, the gate drops outliers, refined costs remove the ray
spacing, a boundary instance explains several pieces, NaN is refused."""
import numpy as np
import pytest
from ray_scenes import (BOUNDARY, CROSSING, DIVIDER, element_points,
                        element_rays)

from projects.maprf.matchers import (MapToRayMatcher, RayGroups,
                                     map_to_ray_cost)
from projects.maprf.registry import MATCHERS
from projects.maprf.structures import (LabelledRays, MapElements,
                                       MapPrediction)


def scene_rays():
    return LabelledRays.concatenate([
        element_rays(DIVIDER, 7, 0), element_rays(CROSSING, 3, 1),
        element_rays(BOUNDARY, 12, 2)])


def test_ray_groups_by_instance():
    groups = RayGroups.from_rays(scene_rays(), max_rays=50)
    assert groups.instances.tolist() == [3, 7, 12]
    assert groups.labels.tolist() == [1, 0, 2]
    assert groups.valid.sum(1).tolist() == [50, 50, 50]
    # evenly spaced over the group: first and near-last rays kept
    first = element_rays(DIVIDER, 7, 0)
    np.testing.assert_allclose(groups.directions[1, 0], first.directions[0])
    few = RayGroups.from_rays(element_rays(DIVIDER, 7, 0), max_rays=400)
    assert few.valid.sum() == 191 and few.valid.shape == (1, 400)


@pytest.mark.parametrize('polyline, label', [(DIVIDER, 0), (BOUNDARY, 2),
                                             (CROSSING, 1)])
def test_exact_prediction_costs_nothing_in_every_order(polyline, label):
    groups = RayGroups.from_rays(element_rays(polyline, 5, label),
                                 max_rays=400)
    points = element_points(polyline)
    closed = label == 1
    orders = ([np.roll(points[:-1], s, axis=0) for s in (0, 3, 11)]
              if closed else [points, points[::-1]])
    for ordered in orders:
        if closed:
            ordered = np.concatenate([ordered, ordered[:1]])
        cost, _ = map_to_ray_cost(ordered[None], groups)
        assert cost[0, 0] == pytest.approx(0.0, abs=1e-9)


def test_offset_perpendicular_to_the_rays_costs_the_offset():
    # a bar across the view 10 m ahead of a camera at the origin, at its
    # height: rays in the z = 0 plane; a prediction 0.3 m higher is 0.3 m
    # off every ray
    bar = [[10.0, -1.0, 0.0], [10.0, 1.0, 0.0]]
    groups = RayGroups.from_rays(
        element_rays(bar, 1, 0, camera=np.zeros(3)), max_rays=400)
    points = element_points(bar) + [0.0, 0.0, 0.3]
    cost, _ = map_to_ray_cost(points[None], groups)
    assert cost[0, 0] == pytest.approx(0.3, abs=1e-9)
    # reaching 1 m beyond the rays' extent costs the gap
    longer = element_points([[10.0, -1.0, 0.0], [10.0, 2.0, 0.0]])
    cost, _ = map_to_ray_cost(longer[None], groups)
    assert 0.1 < cost[0, 0] < 1.0


def test_points_behind_the_camera_are_compared_with_its_centre():
    groups = RayGroups.from_rays(element_rays(DIVIDER, 1, 0), max_rays=400)
    behind = element_points(DIVIDER) * [-1.0, 1.0, 1.0]  # mirrored behind
    cost, _ = map_to_ray_cost(behind[None], groups)
    camera = np.array([0.0, 0.0, 1.5])
    assert cost[0, 0] >= np.abs(behind - camera).sum(1).min()


def prediction(points, labels, scores):
    return MapPrediction('s/000', MapElements(labels, np.stack(points),
                                              scores))


def test_matcher_assigns_one_to_one_and_reports_instances():
    matcher = MATCHERS.build(dict(type='MapToRayMatcher', max_rays=400))
    pred = prediction([element_points(BOUNDARY), element_points(DIVIDER),
                       element_points(CROSSING)], [2, 0, 1], [0.8, 0.9, 0.7])
    matches = matcher.match(pred, scene_rays())
    pairs = dict(zip(matches.kept.tolist(), matches.instances.tolist()))
    assert pairs == {0: 12, 1: 7, 2: 3}
    np.testing.assert_allclose(matches.geometric_costs, 0.0, atol=1e-9)
    # 64 rays per group: the slot rays miss the points by a ray spacing,
    # which the refinement on all 191 rays removes
    coarse = MapToRayMatcher(max_rays=64, fine_rays=None).match(
        pred, scene_rays())
    assert 0 < coarse.geometric_costs.max() < 0.1
    refined = MapToRayMatcher(max_rays=64).match(pred, scene_rays())
    np.testing.assert_allclose(refined.geometric_costs, 0.0, atol=1e-9)
    assert refined.kept.tolist() == coarse.kept.tolist()
    np.testing.assert_allclose(
        matches.costs, matches.class_costs + matches.geometric_costs)
    assert matches.select(pred).elements.labels.tolist() == [2, 0, 1]


def test_refinement_keeps_a_long_element_the_coarse_rays_gate_out():
    # 20 rays along a 60 m boundary seen from the side: the points between
    # them are metres off their slot rays
    side = [[-30.0, -8.0, 0.0], [30.0, -8.0, 0.0]]
    rays = element_rays(side, 4, 2, dense=381)
    pred = prediction([element_points(side, dense=381)], [2], [0.9])
    coarse = MapToRayMatcher(max_rays=20, fine_rays=None)
    assert len(coarse.match(pred, rays)) == 0
    refined = MapToRayMatcher(max_rays=20, fine_rays=400).match(pred, rays)
    assert refined.kept.tolist() == [0]
    assert refined.geometric_costs[0] < 0.05


def test_a_boundary_instance_explains_each_of_its_pieces():
    # one 2D instance (a ring) whose rays show two pieces: both pieces are
    # kept, a third one off the rays is not; for dividers only one is
    near = [[4.0, -6.0, 0.0], [16.0, -6.0, 0.0]]
    far = [[18.0, -6.0, 0.0], [28.0, -6.0, 0.0]]
    rays = LabelledRays.concatenate([element_rays(near, 9, 2),
                                     element_rays(far, 9, 2)])
    off = element_points(far) + [0.0, 3.0, 0.0]
    pred = prediction([element_points(near), element_points(far), off],
                      [2, 2, 2], [0.9, 0.8, 0.7])
    matches = MapToRayMatcher().match(pred, rays)
    assert sorted(matches.kept.tolist()) == [0, 1]
    assert matches.instances.tolist() == [9, 9]
    assert matches.geometric_costs.max() < 0.05
    one = MapToRayMatcher(shared_classes=()).match(pred, rays)
    assert len(one) == 1
    rays.classes[:] = 0
    as_dividers = prediction([element_points(near), element_points(far)],
                             [0, 0], [0.9, 0.8])
    assert len(MapToRayMatcher().match(as_dividers, rays)) == 1


def test_wrong_class_loses():
    matcher = MapToRayMatcher()
    same = element_points(DIVIDER)
    pred = prediction([same, same], [2, 0], [0.9, 0.6])  # boundary first
    matches = matcher.match(pred, element_rays(DIVIDER, 7, 0))
    assert matches.kept.tolist() == [1]


def test_gate_drops_outliers_and_low_scores():
    rays = element_rays(DIVIDER, 7, 0)
    far = element_points(DIVIDER) + [0.0, 4.0, 1.0]
    pred = prediction([far], [0], [0.9])
    assert len(MapToRayMatcher().match(pred, rays)) == 0
    assert len(MapToRayMatcher(max_geometric_cost=10.0).match(pred,
                                                              rays)) == 1
    low = prediction([element_points(DIVIDER)], [0], [0.05])
    assert len(MapToRayMatcher(min_score=0.1).match(low, rays)) == 0


def test_rays_of_other_frames_are_ignored():
    rays = element_rays(DIVIDER, 7, 0)
    rays.frames[:] = 1
    pred = prediction([element_points(DIVIDER)], [0], [0.9])
    assert len(MapToRayMatcher().match(pred, rays)) == 0


def test_nan_prediction_is_refused_naming_the_frame():
    points = element_points(DIVIDER)
    points[4, 2] = np.nan
    pred = prediction([points], [0], [0.9])
    with pytest.raises(ValueError, match='s/000.*NaN'):
        MapToRayMatcher().match(pred, element_rays(DIVIDER, 7, 0))
