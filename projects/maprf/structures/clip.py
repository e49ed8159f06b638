"""Clipping polylines to an axis-aligned XY box (the perception range)."""
from typing import List, Sequence

import numpy as np

__all__ = ['clip_polyline']


def _segment_window(p0, p1, box):
    """Liang-Barsky: the parameter window [t0, t1] of each segment inside
    the XY box (t0 > t1 where a segment misses it)."""
    d = p1[:, :2] - p0[:, :2]
    t0 = np.zeros(len(d))
    t1 = np.ones(len(d))
    bounds = ((0, box[0], -1), (0, box[2], 1), (1, box[1], -1),
              (1, box[3], 1))
    with np.errstate(divide='ignore', invalid='ignore'):
        for axis, limit, sign in bounds:
            q = sign * (limit - p0[:, axis])  # distance inside, >= 0 is in
            r = sign * d[:, axis]
            t = q / r
            parallel = r == 0
            t0 = np.where(r < 0, np.maximum(t0, t), t0)
            t1 = np.where(r > 0, np.minimum(t1, t), t1)
            t1 = np.where(parallel & (q < 0), -1.0, t1)
    return t0, t1


def clip_polyline(points: np.ndarray, box: Sequence[float],
                  min_length: float = 0.0) -> List[np.ndarray]:
    """The pieces of a polyline inside an XY box; z (if any) is interpolated
    at the cuts. A closed ring (first point equal to the last) that lies
    inside stays closed; one that is cut becomes open pieces, joined across
    its seam.

    Args:
        points (ndarray): (V, D) polyline, D = 2 or 3, metres.
        box (Sequence[float]): x_min, y_min, x_max, y_max, metres.
        min_length (float): drop pieces shorter than this (XY), metres.

    Returns:
        list[ndarray]: pieces (V_i, D), V_i >= 2, in order along the line.
    """
    points = np.asarray(points, dtype=np.float64)
    p0, p1 = points[:-1], points[1:]
    t0, t1 = _segment_window(p0, p1, box)
    inside = t0 <= t1
    if not inside.any():
        return []
    start = p0 + (p1 - p0) * t0[:, None]
    end = p0 + (p1 - p0) * t1[:, None]
    # a piece continues from segment i to i + 1 when i ends at its end
    # point and i + 1 starts at its start point
    joins = inside[:-1] & inside[1:] & (t1[:-1] >= 1) & (t0[1:] <= 0)
    pieces = []
    index = np.flatnonzero(inside)
    breaks = np.flatnonzero(~joins[index[:-1]]) + 1 if len(index) > 1 else []
    for run in np.split(index, breaks):
        pieces.append(np.concatenate([start[run[:1]], end[run]]))
    closed = len(points) > 2 and np.allclose(points[0], points[-1])
    if (closed and len(pieces) > 1 and inside[0] and inside[-1] and
            t0[0] <= 0 and t1[-1] >= 1):
        pieces[0] = np.concatenate([pieces.pop()[:-1], pieces[0]])
    out = []
    for piece in pieces:
        length = np.linalg.norm(np.diff(piece[:, :2], axis=0), axis=1).sum()
        if len(piece) >= 2 and length >= min_length and length > 0:
            out.append(piece)
    return out
