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
