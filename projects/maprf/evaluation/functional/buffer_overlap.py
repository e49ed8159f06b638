"""Whether the XY buffers of two polylines intersect (the protocol's
pre-filter: a pair is scored only if the flat-cap, mitre-join buffers of
half-width ``width`` around both lines intersect).

The answer is shapely's. Shapely is only asked where a cheap geometric test
cannot decide: if a point p of line A and a point q of line B are at most
``width`` apart, and each is farther than 1.1 * ``width`` (in XY) from both
ends of its own line (:func:`interior_points`), then the midpoint of p and q
lies in both buffers. It is within width / 2 of each line, and its nearest
point on each line is not an end, so no flat cap cuts it off; the extra 0.1
* width covers GEOS's simplification of the input line (width / 100). Such
pairs are passed as ``sure``; zero-length lines, lines shorter than about
2.2 * width and pairs that are close only near their ends go to shapely.
"""
import numpy as np
import shapely

__all__ = ['interior_points', 'buffers_intersect']


def interior_points(points: np.ndarray, width: float) -> np.ndarray:
    """Points farther than 1.1 * width (XY) from both ends of their line.

    Args:
        points (ndarray): (N, S, D) polylines, metres.
        width (float): buffer half-width, metres.

    Returns:
        ndarray: (N, S) bool.
    """
    xy = points[..., :2]
    limit = (1.1 * width)**2
    first = ((xy - xy[:, :1])**2).sum(-1)
    last = ((xy - xy[:, -1:])**2).sum(-1)
    return (first > limit) & (last > limit)


def _buffers(points, width):
    lines = shapely.linestrings(np.ascontiguousarray(points[..., :2]))
    return shapely.buffer(lines, width, cap_style='flat', join_style='mitre')


def buffers_intersect(a_points: np.ndarray,
                      b_points: np.ndarray,
                      a_index: np.ndarray,
                      b_index: np.ndarray,
                      width: float,
                      sure: np.ndarray = None) -> np.ndarray:
    """Intersection of the XY buffers of line pairs.

    Args:
        a_points (ndarray): (Na, S, D) points of the first lines, metres.
        b_points (ndarray): (Nb, T, D) points of the second lines, metres.
        a_index (ndarray): (K,) int, the first line of each pair.
        b_index (ndarray): (K,) int, the second line of each pair.
        width (float): buffer half-width, metres (the protocol's 2.0).
        sure (ndarray, optional): (K,) bool, pairs known to intersect: two
            :func:`interior_points` at most ``width`` apart.

    Returns:
        ndarray: (K,) bool, True where the two buffers intersect (touching
        counts), exactly as shapely decides.
    """
    result = np.zeros(len(a_index), dtype=bool)
    if sure is not None:
        result |= sure
    rest = np.flatnonzero(~result)
    if len(rest):
        a_used, a_inv = np.unique(a_index[rest], return_inverse=True)
        b_used, b_inv = np.unique(b_index[rest], return_inverse=True)
        a_buf = _buffers(a_points[a_used], width)
        b_buf = _buffers(b_points[b_used], width)
        result[rest] = shapely.intersects(a_buf[a_inv], b_buf[b_inv])
    return result
