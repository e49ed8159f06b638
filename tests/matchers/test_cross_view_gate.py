"""The cross-view gate of Map-to-Ray Matching: a prediction misplaced along
its own frame's rays passes the frame's gate and is caught in an
auxiliary frame; an instance the auxiliary frames do not see is judged by
its own frame; a view that sees part of an element judges that part."""
import numpy as np
import pytest
from ray_scenes import CAMERA, DIVIDER, element_points, element_rays

from projects.maprf.matchers import MapToRayMatcher, cross_view_costs
from projects.maprf.structures import (AuxiliaryViews, LabelledRays,
                                       MapElements, MapPrediction)

#: a stop line across the lane, 12 m ahead (instance 4, class divider)
STOP_LINE = [[12.0, -3.0, 0.0], [12.0, 3.0, 0.0]]


def on_own_rays(points, scale):
    """The points moved along the frame's rays through them, ``scale`` x
    as far from its camera: on the frame's own rays still (a ground
    element at 1.5 m below the camera: 1.2 puts it 0.3 m too low and 20 %
    too far, 2 / 3 puts it 0.5 m too high and a third too near)."""
    return CAMERA + scale * (points - CAMERA)


def view(polylines, instances, shift, labels=None):
    """An auxiliary frame whose ego sits at ``shift`` (x, y, metres) in the
    reference frame's ego frame (same heading), its camera at CAMERA in
    its own ego frame, seeing ``polylines`` (reference frame)."""
    shift = np.array([shift[0], shift[1], 0.0])
    labels = labels or [0] * len(polylines)
    rays = LabelledRays.concatenate([
        element_rays(np.asarray(p) - shift, i, c)
        for p, i, c in zip(polylines, instances, labels)])
    ref2view = np.eye(4)
    ref2view[:3, 3] = -shift
    return AuxiliaryViews([rays], ref2view[None], ['s/001'])


def prediction(*polylines):
    points = np.stack(polylines)
    return MapPrediction('s/000', MapElements(np.zeros(len(points)), points,
                                              np.ones(len(points))))


@pytest.mark.parametrize('polyline, scale, shift', [
    # 2.4 m too far; the frame 2 s later (10 m/s) has passed it
    (STOP_LINE, 1.2, (20.0, 0.0)),
    # 0.5 m too high; the ego changed lanes (a divider parallel to a
    # straight drive has no parallax: docs/self_training.md)
    (DIVIDER, 2 / 3, (10.0, 3.5)),
])
def test_misplaced_along_its_own_rays_is_caught_in_another_view(
        polyline, scale, shift):
    rays = element_rays(polyline, 4, 0)
    exact = element_points(polyline)
    misplaced = on_own_rays(exact, scale)
    # the frame's own gate cannot tell: both lie on the frame's rays
    single = MapToRayMatcher()
    assert single.match(prediction(exact), rays).kept.tolist() == [0]
    assert single.match(prediction(misplaced), rays).kept.tolist() == [0]
    # the auxiliary frame's rays of instance 4 can
    gated = MapToRayMatcher(max_view_cost=0.5)
    assert gated.needs_views and not single.needs_views
    views = view([polyline], [4], shift)
    kept = gated.match(prediction(exact), rays, views=views)
    assert kept.kept.tolist() == [0] and kept.instances.tolist() == [4]
    assert len(gated.match(prediction(misplaced), rays, views=views)) == 0
    costs = cross_view_costs(np.stack([exact, misplaced]), [4, 4], views)
    assert costs[0, 0] < 0.05 and costs[1, 0] > 0.5
    # and without views the gate has nothing to measure with
    assert len(gated.match(prediction(misplaced), rays)) == 1


def test_an_instance_the_auxiliary_frames_do_not_see_is_judged_by_its_own():
    rays = LabelledRays.concatenate([element_rays(DIVIDER, 7, 0),
                                     element_rays(STOP_LINE, 4, 0)])
    divider = on_own_rays(element_points(DIVIDER), 2 / 3)
    stop = on_own_rays(element_points(STOP_LINE), 1.2)
    # the auxiliary frame sees the stop line (4) and another element (9),
    # not the divider (7)
    views = view([STOP_LINE, [[30.0, 5.0, 0.0], [40.0, 5.0, 0.0]]], [4, 9],
                 (20.0, 0.0))
    costs = cross_view_costs(np.stack([divider, stop]), [7, 4], views)
    assert np.isnan(costs[0, 0]) and costs[1, 0] > 0.5
    matches = MapToRayMatcher(max_view_cost=0.5).match(
        prediction(divider, stop), rays, views=views)
    assert matches.kept.tolist() == [0] and matches.instances.tolist() == [7]
    # its own gate still judges it: moved off its rays, it is dropped
    off = element_points(DIVIDER) + [0.0, 0.0, 1.5]
    assert len(MapToRayMatcher(max_view_cost=0.5).match(
        prediction(off), rays, views=views)) == 0


def test_a_view_that_sees_part_of_an_element_judges_that_part():
    """The frame 10 m ahead, one lane over, sees the divider only from
    x = 14 m on (the rest left its cameras' view): the exact prediction is
    kept, the one too high is not; a view that sees fewer than
    ``min_view_points`` of its points does not vote."""
    rays = element_rays(DIVIDER, 7, 0)
    seen = [[14.0, 2.0, 0.0], [25.0, 2.0, 0.0]]
    views = view([seen], [7], (10.0, 3.5))
    exact = element_points(DIVIDER)
    gated = MapToRayMatcher(max_view_cost=0.5)
    assert len(gated.match(prediction(exact), rays, views=views)) == 1
    too_high = on_own_rays(exact, 2 / 3)
    assert len(gated.match(prediction(too_high), rays, views=views)) == 0
    few = MapToRayMatcher(max_view_cost=0.5, min_view_points=10_000)
    assert len(few.match(prediction(too_high), rays, views=views)) == 1


def test_cross_view_settings_are_recorded_only_when_on():
    assert 'max_view_cost' not in MapToRayMatcher().settings()
    assert MapToRayMatcher(max_view_cost=0.7).settings()[
        'max_view_cost'] == 0.7
    with pytest.raises(ValueError, match='max_view_cost'):
        MapToRayMatcher(max_view_cost=0.0)
