"""Permutation-equivalent point orders of map elements (training only).

An open polyline reads the same in both directions; a closed ring (first
point repeated last) from any of its vertices. The Hungarian assigner
compares a prediction with every equivalent order of its target and uses
the cheapest one (MapTR's permutation-equivalent modelling). The evaluation
needs none of this: Chamfer distance ignores point order.
"""
import numpy as np

__all__ = ['permutation_indices', 'permute_points']


def permutation_indices(num_points: int):
    """Index tables of the equivalent orders of ``num_points`` points.

    Args:
        num_points (int): points per element, P >= 2.

    Returns:
        tuple: ``open_index`` (2, P), the forward and reversed orders, and
        ``closed_index`` (P - 1, P), the P - 1 cyclic shifts of a closed ring
        whose last point repeats its first (each shift closed again).
    """
    if num_points < 2:
        raise ValueError(f'num_points must be >= 2, got {num_points}')
    forward = np.arange(num_points)
    open_index = np.stack([forward, forward[::-1]])
    ring = num_points - 1
    shifts = (np.arange(ring)[:, None] + np.arange(ring)[None]) % ring
    closed_index = np.concatenate([shifts, shifts[:, :1]], axis=1)
    return open_index, closed_index


def permute_points(points, closed):
    """All equivalent orders of each element, padded to one count.

    Works on numpy arrays and torch tensors alike.

    Args:
        points (ndarray | Tensor): (N, P, D) element points, any frame.
        closed (ndarray | Tensor): (N,) bool, True for closed rings.

    Returns:
        tuple: ``orders`` (N, S, P, D) with S = max(2, P - 1): the equivalent
        orders of each element, padding slots repeating its first order; and
        ``valid`` (N, S) bool, False on padding slots (open elements have 2
        valid orders, closed rings P - 1).
    """
    num, num_points = points.shape[:2]
    open_index, closed_index = permutation_indices(num_points)
    slots = max(2, num_points - 1)
    open_index, closed_index = (np.concatenate(
        [idx, np.repeat(idx[:1], slots - len(idx), axis=0)])
                                for idx in (open_index, closed_index))
    closed_np = np.asarray(closed.cpu() if hasattr(closed, 'cpu') else closed,
                           dtype=bool)
    index = np.where(closed_np[:, None, None], closed_index[None],
                     open_index[None])
    valid = np.zeros((num, slots), dtype=bool)
    valid[:, :2] = True
    valid[closed_np, :num_points - 1] = True
    rows = np.arange(num)[:, None, None]
    orders = points[rows, index]
    if hasattr(points, 'new_tensor'):
        valid = points.new_tensor(valid, dtype=bool)
    return orders, valid
