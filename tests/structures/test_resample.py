import numpy as np
import pytest
from shapely.geometry import LineString

from projects.maprf.structures import (pad_polylines, polyline_lengths,
                                       resample_polylines)


def shapely_resample(points, num):
    line = LineString(points)
    return np.array([
        list(line.interpolate(d).coords)
        for d in np.linspace(0, line.length, num)
    ]).reshape(num, points.shape[1])


def random_polylines(rng, count):
    lines = []
    for _ in range(count):
        vertices, dims = int(rng.integers(2, 30)), int(rng.choice([2, 3]))
        line = rng.normal(size=(vertices, dims)) * rng.choice([0.01, 1, 10])
        if rng.random() < 0.3:  # a repeated vertex, vertical in 3-D
            k = int(rng.integers(0, vertices))
            line = np.insert(line, k, line[k], axis=0)
            if dims == 3:
                line[k, 2] += 1.0
        lines.append(line)
    return lines


EDGE_CASES = [
    np.array([[0, 0, 0], [0, 0, 5], [1, 0, 5.]]),  # vertical at the start
    np.array([[0, 0, 0], [1, 0, 0], [1, 0, 5.]]),  # vertical at the end
    np.array([[0, 0, 0], [33, 0, 0], [33, 0, 5.], [99, 0, 5]]),  # on vertex
    np.array([[1, 1, 0], [1, 1, 2.]]),  # zero XY length
    np.array([[1, 1], [1, 1.]]),  # zero length
    np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2.]]),
    np.array([[0, 0], [1, 0], [1, 0], [2, 0.]]),  # repeated vertex
]


@pytest.mark.parametrize('line', EDGE_CASES)
def test_edge_cases_equal_shapely_bitwise(line):
    for num in (2, 20, 100):
        np.testing.assert_array_equal(
            resample_polylines([line], num)[0], shapely_resample(line, num))


def test_random_polylines_equal_shapely_bitwise():
    rng = np.random.default_rng(0)
    for line in random_polylines(rng, 200):
        np.testing.assert_array_equal(
            resample_polylines([line], 100)[0], shapely_resample(line, 100))


def test_batch_equals_one_by_one():
    rng = np.random.default_rng(1)
    lines = [p[:, :2] for p in random_polylines(rng, 3000)]
    batch = resample_polylines(lines, 20)
    assert batch.shape == (3000, 20, 2)
    for i in range(0, 3000, 97):
        np.testing.assert_array_equal(batch[i],
                                      resample_polylines([lines[i]], 20)[0])


def test_length_is_xy_and_z_interpolated():
    line = np.array([[0, 0, 0], [3, 4, 10.]])
    assert polyline_lengths([line])[0] == 5.0
    out = resample_polylines([line], 3)[0]
    np.testing.assert_allclose(out[1], [1.5, 2, 5])


def test_array_input_and_padding():
    lines = [np.zeros((2, 3)), np.ones((4, 3))]
    padded, num = pad_polylines(lines)
    assert padded.shape == (2, 4, 3) and num.tolist() == [2, 4]
    np.testing.assert_array_equal(padded[0, 2:], 0)
    assert resample_polylines(np.zeros((5, 7, 2)), 10).shape == (5, 10, 2)
    assert resample_polylines([], 10).shape == (0, 10, 2)


def test_bad_input():
    with pytest.raises(ValueError, match='num_points'):
        resample_polylines([np.zeros((2, 2))], 1)
    with pytest.raises(ValueError, match='mix dimensions'):
        pad_polylines([np.zeros((2, 2)), np.zeros((2, 3))])
