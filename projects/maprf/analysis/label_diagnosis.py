"""Where a ray-based label set loses quality, stage by stage: how far each
2D instance's lifted points are from the GT (before fitting), how far each
ray's lifted point is from the same ray's point on the true surface, how
many instances survive grouping, how many elements the fitting makes. Pure
functions over one frame; ``tools/label_diagnosis.py`` runs them over a
data root beside the label AP after fitting."""
from typing import Dict, Sequence

import numpy as np

from ..structures import MAP_CLASSES, MapJSONSample

__all__ = ['distance_to_polylines', 'instance_lift_errors', 'ray_lift_errors',
           'offset_residuals', 'band_means']


def distance_to_polylines(points: np.ndarray,
                          polylines: Sequence[np.ndarray]) -> np.ndarray:
    """Distance of each point to the nearest of some polylines.

    Args:
        points (ndarray): (K, D) points, metres.
        polylines (Sequence[ndarray]): (V_i, D') polylines, D' >= D, V_i
            >= 2 (only their first D coordinates count), same frame.

    Returns:
        ndarray: (K,) metres; inf where there is no polyline.
    """
    dims = points.shape[1]
    segments = [np.stack([p[:-1, :dims], p[1:, :dims]], 1)
                for p in polylines if len(p) >= 2]
    if not segments or not len(points):
        return np.full(len(points), np.inf)
    seg = np.concatenate(segments)  # (S, 2, D)
    a, ab = seg[:, 0], seg[:, 1] - seg[:, 0]
    t = np.einsum('ksd,sd->ks', points[:, None] - a[None], ab)
    t = np.clip(t / np.maximum((ab * ab).sum(1), 1e-12), 0.0, 1.0)
    gap = points[:, None] - (a[None] + t[..., None] * ab[None])
    return np.sqrt((gap * gap).sum(-1).min(1))


def _in_range(points: np.ndarray, pc_range: Sequence[float]) -> np.ndarray:
    """(K,) bool: the points' x and y inside the range (x_min, y_min, ...,
    x_max, y_max, ...)."""
    return ((points[:, 0] >= pc_range[0]) & (points[:, 0] <= pc_range[3]) &
            (points[:, 1] >= pc_range[1]) & (points[:, 1] <= pc_range[4]))


def instance_lift_errors(points: np.ndarray, classes: np.ndarray,
                         instances: np.ndarray, gt: MapJSONSample,
                         pc_range: Sequence[float],
                         dims: int = 3) -> Dict[str, np.ndarray]:
    """Per 2D instance of a frame, the median distance of its points inside
    the perception range to the frame's GT elements of its class.

    Args:
        points (ndarray): (M, 3) lifted points, ego frame, metres.
        classes (ndarray): (M,) class ids.
        instances (ndarray): (M,) instance ids.
        gt (MapJSONSample): the frame's GT.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        dims (int): 3, or 2 for BEV distances.

    Returns:
        dict: class name -> (I,) one median per instance with points in
        the range, metres (inf where the frame has no GT of its class).
    """
    inside = _in_range(points, pc_range)
    out = {}
    for cls, name in enumerate(MAP_CLASSES):
        rows = np.flatnonzero(inside & (classes == cls))
        lines = [p for p, k in zip(gt.polylines, gt.labels) if k == cls]
        distance = distance_to_polylines(points[rows, :dims], lines)
        ids = instances[rows]
        out[name] = np.array([np.median(distance[ids == i])
                              for i in np.unique(ids)])
    return out


def ray_lift_errors(lifted: np.ndarray, true: np.ndarray, valid: np.ndarray,
                    pc_range: Sequence[float]):
    """How far each ray's lifted point is from the same ray's point on the
    true surface, for the rays that meet both within the range (the true
    point's x and y inside it).

    Args:
        lifted (ndarray): (M, 3) lifted points, ego frame, metres.
        true (ndarray): (M, 3) the same rays on the true surface.
        valid (ndarray): (M,) bool, rays that meet both surfaces.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.

    Returns:
        tuple: ``rows`` (K,) the rays' indices, ``height`` (K,) lifted
        minus true z and ``sideways`` (K,) the BEV distance, metres.
    """
    rows = np.flatnonzero(valid & _in_range(true, pc_range))
    gap = lifted[rows] - true[rows]
    return rows, gap[:, 2], np.hypot(gap[:, 0], gap[:, 1])


def offset_residuals(values: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """What is left of values after one offset per group (its median): how
    much of an error a single constant per group, e.g. one elevation per
    instance, cannot remove.

    Args:
        values (ndarray): (K,) values.
        groups (ndarray): (K,) group of each value (any integer ids).

    Returns:
        ndarray: (K,) values minus their group's median.
    """
    if not len(values):
        return values.copy()
    _, index = np.unique(groups, return_inverse=True)
    index = index.ravel()
    order = np.argsort(index, kind='stable')
    ends = np.flatnonzero(np.diff(index[order])) + 1
    medians = np.array([np.median(part)
                        for part in np.split(values[order], ends)])
    return values - medians[index]


def band_means(values: np.ndarray, positions: np.ndarray,
               edges: Sequence[float]) -> list:
    """The mean of the values whose positions fall in each band
    ``[edges[i], edges[i + 1])``, e.g. the rays' signed height errors by the
    lateral position of their true points.

    Args:
        values (ndarray): (K,) values.
        positions (ndarray): (K,) the position of each, same units as
            ``edges``.
        edges (Sequence[float]): B + 1 increasing band edges (may be
            infinite).

    Returns:
        list: B means (None for a band with no value).
    """
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (positions >= lo) & (positions < hi)
        out.append(float(values[inside].mean()) if inside.any() else None)
    return out
