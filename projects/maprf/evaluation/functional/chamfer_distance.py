"""Chamfer distance between polylines given as point sequences.

CD(A, B) = (mean_a min_b |a - b| + mean_b min_a |a - b|) / 2, Euclidean over
all coordinates (x, y in BEV; x, y, z in 3D), as in MapTR's evaluation. The
squared differences are summed coordinate by coordinate and the square root
taken of the minima (the same numbers as ``scipy.spatial.distance.cdist``,
since the square root is monotonic and correctly rounded).
"""
import numpy as np

__all__ = ['bounding_boxes', 'chamfer_lower_bound', 'chamfer_distance_pairs']

#: Pairs per chunk: small chunks keep the (chunk, S, T) matrices in cache.
_CHUNK = 64


def _squared_distances(a, b):
    """(K, S, D), (K, T, D) -> (K, S, T) squared Euclidean distances."""
    sq = np.subtract(a[:, :, None, 0], b[:, None, :, 0])
    sq *= sq
    for d in range(1, a.shape[2]):
        diff = np.subtract(a[:, :, None, d], b[:, None, :, d])
        diff *= diff
        sq += diff
    return sq


def chamfer_distance_pairs(a, b, a_mask=None, b_mask=None):
    """Chamfer distance of each pair (a[k], b[k]), and optionally the
    closest approach between chosen points of the two.

    Args:
        a (ndarray): (K, S, D) points of the first polylines, metres.
        b (ndarray): (K, T, D) points of the second polylines, metres.
        a_mask (ndarray, optional): (K, S) bool, points of a to consider for
            the closest approach; with ``b_mask``.
        b_mask (ndarray, optional): (K, T) bool, points of b likewise.

    Returns:
        ndarray | tuple: (K,) float64 Chamfer distances, metres; with masks
        also (K,) the smallest distance between a masked point of a[k] and
        a masked point of b[k] (inf if there is none).
    """
    out = np.empty(len(a))
    closest = np.full(len(a), np.inf) if a_mask is not None else None
    for start in range(0, len(a), _CHUNK):
        sl = slice(start, start + _CHUNK)
        sq = _squared_distances(a[sl], b[sl])
        out[sl] = (np.sqrt(sq.min(axis=2)).mean(axis=-1) +
                   np.sqrt(sq.min(axis=1)).mean(axis=-1)) / 2
        if closest is not None:
            sq += np.where(b_mask[sl], 0.0, np.inf)[:, None, :]
            row_min = np.where(a_mask[sl], sq.min(axis=2), np.inf)
            closest[sl] = np.sqrt(row_min.min(axis=1))
    return out if closest is None else (out, closest)


def bounding_boxes(points: np.ndarray) -> np.ndarray:
    """(N, S, D) points -> (N, 2, D) axis-aligned boxes (min, max)."""
    return np.stack([points.min(axis=1), points.max(axis=1)], axis=1)


def _mean_distance_to_boxes(points, boxes):
    """(K, S, D) points, (K, 2, D) boxes -> (K,) mean distance of the points
    of each pair to its box."""
    out = np.empty(len(points))
    for start in range(0, len(points), 16 * _CHUNK):
        sl = slice(start, start + 16 * _CHUNK)
        p, box = points[sl], boxes[sl]
        below = box[:, None, 0] - p
        np.maximum(below, 0, out=below)
        above = p - box[:, None, 1]
        np.maximum(above, 0, out=above)
        below += above
        below *= below
        out[sl] = np.sqrt(below.sum(-1)).mean(-1)
    return out


def chamfer_lower_bound(a, b, a_boxes, b_boxes):
    """A cheap lower bound of the Chamfer distance of each pair.

    Each point's distance to the other polyline is at least its distance to
    that polyline's bounding box, so the bound never exceeds the true value.

    Args:
        a (ndarray): (K, S, D) points of the first polylines, metres.
        b (ndarray): (K, T, D) points of the second polylines, metres.
        a_boxes (ndarray): (K, 2, D) bounding boxes of a (min, max).
        b_boxes (ndarray): (K, 2, D) bounding boxes of b.

    Returns:
        ndarray: (K,) lower bounds, metres.
    """
    return (_mean_distance_to_boxes(a, b_boxes) +
            _mean_distance_to_boxes(b, a_boxes)) / 2
