import numpy as np
import pytest

from projects.maprf.structures import MapElements


def test_from_polylines_resamples_and_selects():
    elements = MapElements.from_polylines(
        [0, 1], [np.array([[0, 0, 0], [10, 0, 1.]]),
                 np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0.]])],
        num_points=20, scores=[0.5, 0.9])
    assert elements.points.shape == (2, 20, 3)
    assert elements.closed.tolist() == [False, True]
    assert len(elements[elements.scores > 0.6]) == 1
    assert elements.num_points == 20 and elements.dims == 3


def test_empty_and_validation():
    empty = MapElements.from_polylines([], [], num_points=20)
    assert len(empty) == 0 and empty.points.shape == (0, 20, 3)
    with pytest.raises(ValueError, match='labels'):
        MapElements([0, 1], np.zeros((1, 20, 3)))
    with pytest.raises(ValueError, match='shape'):
        MapElements([0], np.zeros((1, 20, 4)))
    with pytest.raises(ValueError, match='scores'):
        MapElements([0], np.zeros((1, 20, 3)), scores=[1, 2])
    with pytest.raises(ValueError, match='2 instance ids for 1'):
        MapElements([0], np.zeros((1, 20, 3)), instances=[1, 2])


def test_concatenate_keeps_what_every_part_has():
    a = MapElements([0], np.zeros((1, 4, 3)), instances=[5])
    b = MapElements([2, 1], np.ones((2, 4, 3)), instances=[6, 0])
    both = MapElements.concatenate([a, MapElements.empty(4), b], 4)
    assert both.labels.tolist() == [0, 2, 1]
    assert both.instances.tolist() == [5, 6, 0] and both.scores is None
    assert MapElements.concatenate(
        [a, MapElements([1], np.ones((1, 4, 3)))], 4).instances is None
    none = MapElements.concatenate([MapElements.empty(4)], 4)
    assert len(none) == 0 and none.points.shape == (0, 4, 3)
