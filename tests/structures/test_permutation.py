import numpy as np
import torch

from projects.maprf.structures import permutation_indices, permute_points


def test_indices():
    open_index, closed_index = permutation_indices(5)
    assert open_index.tolist() == [[0, 1, 2, 3, 4], [4, 3, 2, 1, 0]]
    assert closed_index.shape == (4, 5)
    assert (closed_index[:, 0] == closed_index[:, -1]).all()
    # every shift visits each ring vertex once
    for row in closed_index:
        assert sorted(row[:-1]) == [0, 1, 2, 3]


def test_open_and_closed_orders_numpy_and_torch():
    points = np.arange(2 * 5 * 3, dtype=float).reshape(2, 5, 3)
    points[1, -1] = points[1, 0]  # closed ring
    closed = np.array([False, True])
    orders, valid = permute_points(points, closed)
    assert orders.shape == (2, 4, 5, 3)
    assert valid.tolist() == [[True, True, False, False], [True] * 4]
    np.testing.assert_array_equal(orders[0, 1], points[0, ::-1])
    for s in range(4):  # each shift is a closed ring of the same vertices
        ring = orders[1, s]
        np.testing.assert_array_equal(ring[0], ring[-1])
        assert {tuple(p) for p in ring[:-1]} == {tuple(p)
                                                 for p in points[1, :-1]}
    t_orders, t_valid = permute_points(torch.tensor(points),
                                       torch.tensor(closed))
    assert isinstance(t_orders, torch.Tensor)
    np.testing.assert_array_equal(t_orders.numpy(), orders)
    np.testing.assert_array_equal(t_valid.numpy(), valid)
