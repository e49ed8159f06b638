"""Curvilinear coordinates of points along a polyline: the station (arc
length) of each point's nearest point on the line and its signed sideways
offset, for many points at once (a k-d tree over the vertices)."""
import numpy as np
from scipy.spatial import cKDTree

__all__ = ['polyline_coordinates']


def polyline_coordinates(points: np.ndarray, polyline: np.ndarray):
    """Station and signed offset of points relative to a dense polyline.

    The nearest vertex is found first, then the nearest point on its two
    segments, so the result is exact where the nearest point of the whole
    line lies next to the nearest vertex (true for points closer to a
    smooth, densely sampled line than its radius of curvature). Beyond the
    line's ends the end segments are extended: stations run below 0 and
    above the length there.

    Args:
        points (ndarray): (M, 2) points, XY, metres.
        polyline (ndarray): (V, 2) polyline, V >= 2, no repeated vertex,
            same frame.

    Returns:
        tuple: ``station`` (M,) metres along the line from its first vertex,
        and ``offset`` (M,) metres from it, positive to the left of the
        line's direction.
    """
    points = np.asarray(points, np.float64).reshape(-1, 2)
    line = np.asarray(polyline, np.float64)
    if len(line) < 2:
        raise ValueError(f'a polyline needs 2 vertices, got {len(line)}')
    step = np.diff(line, axis=0)  # (S, 2)
    length = np.linalg.norm(step, axis=1)
    if (length <= 0).any():
        raise ValueError('the polyline repeats a vertex')
    along = step / length[:, None]
    start = np.concatenate([[0.0], np.cumsum(length)])
    _, vertex = cKDTree(line).query(points)
    # the segments before and after the nearest vertex, (M, 2) indices
    segment = np.clip(np.stack([vertex - 1, vertex], 1), 0, len(step) - 1)
    rel = points[:, None] - line[segment]  # (M, 2, 2)
    t = (rel * along[segment]).sum(-1)
    last = len(step) - 1
    lo = np.where(segment == 0, -np.inf, 0.0)  # the ends extend outwards
    hi = np.where(segment == last, np.inf, length[segment])
    t = np.clip(t, lo, hi)
    gap = rel - t[..., None] * along[segment]
    distance = np.linalg.norm(gap, axis=-1)
    best = distance.argmin(axis=1)
    rows = np.arange(len(points))
    seg, t = segment[rows, best], t[rows, best]
    u = along[seg]
    cross = u[:, 0] * rel[rows, best, 1] - u[:, 1] * rel[rows, best, 0]
    return start[seg] + t, np.copysign(distance[rows, best], cross)
