"""HierarchicalMatcher: instance-level Hungarian against the label set,
point-level order from the permutation set, gate, errors."""
import numpy as np
import pytest
from ray_scenes import BOUNDARY, CROSSING, DIVIDER, element_points

from projects.maprf.matchers import HierarchicalMatcher
from projects.maprf.structures import LabelledRays, MapElements, MapPrediction


def labels():
    return MapElements([0, 1, 2], np.stack([element_points(DIVIDER),
                                            element_points(CROSSING),
                                            element_points(BOUNDARY)]))


def test_orders_and_assignment():
    ring = element_points(CROSSING)
    shifted = np.concatenate([np.roll(ring[:-1], 5, axis=0), ring[5:6]])
    points = np.stack([element_points(BOUNDARY)[::-1], shifted,
                       element_points(DIVIDER) + [0.0, 0.5, 0.0]])
    pred = MapPrediction('s/000', MapElements([2, 1, 0], points,
                                              [0.9, 0.8, 0.7]))
    matches = HierarchicalMatcher().match(pred, LabelledRays.empty(),
                                          labels())
    got = dict(zip(matches.kept.tolist(), matches.targets.tolist()))
    assert got == {0: 2, 1: 1, 2: 0}
    orders = dict(zip(matches.kept.tolist(), matches.orders.tolist()))
    assert orders[0] == 1  # reversed line
    assert orders[1] == 19 - 5  # the ring shifted by 5 of its 19 points
    geometric = dict(zip(matches.kept.tolist(),
                         matches.geometric_costs.tolist()))
    assert geometric[0] == pytest.approx(0.0, abs=1e-9)
    assert geometric[2] == pytest.approx(0.5)  # 0.5 m to the side


def test_wrong_class_loses_and_gate():
    line = element_points(DIVIDER)
    pred = MapPrediction('s/000', MapElements([2, 0], np.stack([line, line]),
                                              [0.9, 0.6]))
    target = MapElements([0], line[None])
    matches = HierarchicalMatcher().match(pred, LabelledRays.empty(), target)
    assert matches.kept.tolist() == [1]
    far = MapPrediction('s/000', MapElements([0], (line + 3.0)[None], [0.9]))
    assert len(HierarchicalMatcher().match(far, LabelledRays.empty(),
                                           target)) == 0


def test_needs_labels():
    pred = MapPrediction('s/000', MapElements([0], element_points(DIVIDER)[
        None], [0.9]))
    with pytest.raises(ValueError, match='s/000.*label-set'):
        HierarchicalMatcher().match(pred, LabelledRays.empty())
    assert len(HierarchicalMatcher().match(
        pred, LabelledRays.empty(), MapElements.empty())) == 0
