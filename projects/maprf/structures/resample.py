"""Arc-length resampling of polylines, vectorized over many polylines.

Length is measured in XY only and z (if present) is interpolated linearly
along that XY parametrisation: exactly what shapely/GEOS
``LineString.interpolate`` does, and so what the Chamfer-AP protocol does
(``np.linspace(0, line.length, n)`` and ``line.interpolate``). The
arithmetic follows GEOS step by step, so results agree with shapely to the
last bit: a distance that falls on a run of vertices with the same XY (a
vertical segment) takes the last of them, distance 0 the first vertex and
the full length the last vertex.
"""
from typing import Sequence, Union

import numpy as np

__all__ = [
    'pad_polylines', 'polyline_lengths', 'resample_polylines',
    'densify_polyline'
]

PolylinesLike = Union[np.ndarray, Sequence[np.ndarray]]


def pad_polylines(polylines: PolylinesLike):
    """Packs polylines with different vertex counts into one array.

    Args:
        polylines (ndarray | Sequence[ndarray]): an (N, V, D) array, or N
            arrays of shape (V_i, D), V_i >= 1.

    Returns:
        tuple: ``padded`` (N, max V_i, D) float64, each polyline padded by
        repeating its last vertex (zero-length segments change neither length
        nor resampling), and ``num_vertices`` (N,) int64.
    """
    if isinstance(polylines, np.ndarray):
        if polylines.ndim != 3:
            raise ValueError('polylines must have shape (N, V, D), got '
                             f'{polylines.shape}')
        return (polylines.astype(np.float64, copy=False),
                np.full(len(polylines), polylines.shape[1], dtype=np.int64))
    num_vertices = np.array([len(p) for p in polylines], dtype=np.int64)
    if len(polylines) == 0:
        return np.zeros((0, 2, 2)), num_vertices
    dims = {np.shape(p)[1] for p in polylines}
    if len(dims) != 1:
        raise ValueError(f'polylines mix dimensions {sorted(dims)}')
    flat = np.concatenate([np.asarray(p, dtype=np.float64)
                           for p in polylines])
    starts = np.concatenate([[0], np.cumsum(num_vertices)[:-1]])
    col = np.arange(num_vertices.max())
    index = starts[:, None] + np.minimum(col[None], num_vertices[:, None] - 1)
    return flat[index], num_vertices


def _segment_xy_lengths(padded):
    """(N, V - 1) XY length of each segment, computed as GEOS does."""
    d = np.diff(padded[..., :2], axis=1)
    return np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])


def _cumulative(seg):
    """(N, V) cumulative length at each vertex, summed left to right as GEOS
    does (so the last column equals shapely's ``length``)."""
    cum = np.zeros((seg.shape[0], seg.shape[1] + 1))
    np.cumsum(seg, axis=1, out=cum[:, 1:])
    return cum


def polyline_lengths(polylines: PolylinesLike) -> np.ndarray:
    """XY lengths of polylines.

    Args:
        polylines: (N, V, D) array or N arrays (V_i, D), metres.

    Returns:
        ndarray: (N,) float64 lengths in XY, metres.
    """
    padded, _ = pad_polylines(polylines)
    return _cumulative(_segment_xy_lengths(padded))[:, -1]


def _first_sample_at_or_after(cum, step, total, num):
    """For each vertex, the first sample index k with t_k >= cum (N, V),
    where t_k = k * step and t_{num-1} = total (np.linspace's values).

    The estimate from the uniform spacing is corrected against the actual
    values, so float rounding cannot put a vertex on the wrong side of a
    sample.
    """
    step, total = step[:, None], total[:, None]

    def t_at(k):
        return np.where(k >= num - 1, total, k * step)

    with np.errstate(divide='ignore', invalid='ignore'):
        k = np.where(step > 0, np.ceil(cum / step), 0)
    k = np.clip(np.nan_to_num(k), 0, num - 1).astype(np.int64)
    for _ in range(num):
        back = (k > 0) & (t_at(k - 1) >= cum)
        ahead = (k < num - 1) & (t_at(k) < cum)
        if not (back.any() or ahead.any()):
            break
        k = k - back + ahead
    return k


#: Polylines per chunk: keeps temporaries small (fresh large arrays are
#: slow to allocate).
_CHUNK = 1024


def resample_polylines(polylines: PolylinesLike,
                       num_points: int) -> np.ndarray:
    """Resamples polylines to points equally spaced in XY arc length.

    Args:
        polylines (ndarray | Sequence[ndarray]): (N, V, D) array or N arrays
            (V_i, D), D = 2 (x, y) or 3 (x, y, z), any frame, metres.
        num_points (int): points per output polyline, >= 2.

    Returns:
        ndarray: (N, num_points, D) float64. A zero-length polyline gives
        its first vertex repeated.
    """
    if num_points < 2:
        raise ValueError(f'num_points must be >= 2, got {num_points}')
    if len(polylines) == 0:
        dims = polylines.shape[-1] if isinstance(polylines,
                                                 np.ndarray) else 2
        return np.zeros((0, num_points, dims))
    chunks = [
        _resample_padded(pad_polylines(polylines[s:s + _CHUNK])[0],
                         num_points)
        for s in range(0, len(polylines), _CHUNK)
    ]
    return chunks[0] if len(chunks) == 1 else np.concatenate(chunks)


def _resample_padded(padded, num_points):
    """(N, V, D) padded polylines -> (N, num_points, D)."""
    n, v, dims = padded.shape
    seg_lengths = _segment_xy_lengths(padded)
    cum = _cumulative(seg_lengths)
    total = cum[:, -1]
    # np.linspace(0, total, num_points) per row, with its exact arithmetic.
    step = total / (num_points - 1)
    t = np.arange(num_points)[None] * step[:, None]
    t[:, -1] = total
    # Segment of each sample: the last vertex whose cumulative length is
    # <= t (GEOS takes the first segment that ends beyond t).
    first_k = _first_sample_at_or_after(cum, step, total, num_points)
    counts = np.bincount(
        (np.arange(n)[:, None] * (num_points + 1) + first_k).ravel(),
        minlength=n * (num_points + 1)).reshape(n, num_points + 1)
    seg = np.clip(np.cumsum(counts[:, :num_points], axis=1) - 1, 0, v - 2)
    rows = np.arange(n)[:, None]
    seg_len = seg_lengths[rows, seg]
    with np.errstate(divide='ignore', invalid='ignore'):
        frac = (t - cum[rows, seg]) / seg_len
    # GEOS: distance 0 gives the first vertex, the full length the last,
    # and a fraction outside (0, 1) the segment's end point itself.
    start = t <= 0
    frac[start | (seg_len <= 0)] = 0.0
    seg[start] = 0
    at_end = (t >= total[:, None]) & ~start
    end = at_end | ((frac >= 1) & ~start)
    seg = np.where(at_end, v - 1, seg + end)
    frac[end] = 0.0
    p0 = padded[rows, seg]
    out = padded[rows, np.minimum(seg + 1, v - 1)]
    out -= p0
    out *= frac[..., None]
    out += p0
    return out


def densify_polyline(points: np.ndarray, spacing: float) -> np.ndarray:
    """Inserts points along each segment so that consecutive points are at
    most ``spacing`` apart (XY); the original vertices (corners) are kept
    and z is interpolated. Segments of zero XY length are dropped.

    Args:
        points (ndarray): (V, D) polyline, D = 2 or 3, metres.
        spacing (float): the largest gap, metres.

    Returns:
        ndarray: (V', D) float64 points, V' >= 2.
    """
    points = np.asarray(points, dtype=np.float64)
    seg = _segment_xy_lengths(points[None])[0]
    keep = np.concatenate([[True], seg > 0])
    points, seg = points[keep], seg[seg > 0]
    if len(points) < 2:
        return np.repeat(points[:1], 2, axis=0)
    pieces = np.maximum(np.ceil(seg / spacing).astype(np.int64), 1)
    index = np.repeat(np.arange(len(seg)), pieces)
    start = np.repeat(np.cumsum(pieces) - pieces, pieces)
    frac = ((np.arange(len(index)) - start) / pieces[index])[:, None]
    inner = points[index] + (points[index + 1] - points[index]) * frac
    return np.concatenate([inner, points[-1:]])
