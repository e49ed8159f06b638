"""The geometric cost of Map-to-Ray Matching (paper, Eq. 12): predicted
points against a ray group resampled into P ordered rays, in the group's
best permutation-equivalent order.

How a group is ordered and resampled. The rays of a 2D instance (raster
pixels, possibly in several cameras) have no order along the element, so a
group is ordered along the prediction it is compared with:

1. every ray of the group is placed at the arc-length position (along the
   predicted polyline, normalised to [0, 1]) of the predicted point nearest
   to it (L1 point-to-ray distance);
2. the group's extent [lo, hi] along the prediction (the least and the
   largest of these positions; a ring's whole perimeter, [0, 1]) is
   resampled at P equally spaced positions; slot k takes the predicted
   vertex nearest to position k and, of the group's rays, the one nearest
   to that vertex;
3. the P slot rays get the equivalent orders of the group's class
   (:func:`permutation_indices`: forward and reversed for a line, the P - 1
   cyclic shifts for a closed crossing ring), and the cost is the least
   over them of ``mean_j D_L1(p_j, r_gamma(j))``, where ``D_L1`` is the L1
   distance between the predicted point and its projection onto the ray
   (the half-ray in front of the camera).

So a prediction lying on its rays costs 0 whatever its point order (the
slots follow the prediction's own parametrisation); one offset
perpendicular to its rays costs the offset; one that reaches beyond its
rays' extent costs the gap, since its points are compared with slot rays
that sit at the group's end. A prediction shorter than its instance is not
penalised (its points all lie on rays): partial elements are still sound
conditions for the NeRF.
"""
import numpy as np

from ..structures import permutation_indices
from .ray_groups import RayGroups, point_ray_distances

__all__ = ['map_to_ray_cost']

#: (prediction, ray, point) entries per chunk of predictions.
_CHUNK = 2_000_000


def _arc_positions(points: np.ndarray) -> np.ndarray:
    """(N, P, 3) -> (N, P) cumulative 3D arc length normalised to [0, 1]
    (all 0 for a polyline of zero length)."""
    steps = np.linalg.norm(np.diff(points, axis=1), axis=-1)
    arc = np.concatenate([np.zeros((len(points), 1)),
                          np.cumsum(steps, axis=1)], axis=1)
    total = arc[:, -1:]
    return np.divide(arc, total, out=np.zeros_like(arc), where=total > 0)


def _chunk_cost(points, groups, closed_group, tables):
    num, num_points = points.shape[:2]
    dist = point_ray_distances(points, groups.origins, groups.directions)
    dist = np.where(groups.valid[None, :, :, None], dist, np.inf)
    arc = _arc_positions(points)  # (n, P)
    rays_ok = groups.valid[None]  # (1, G, R)
    position = np.take_along_axis(arc[:, None, None, :],
                                  dist.argmin(-1)[..., None], -1)[..., 0]
    lo = np.where(rays_ok, position, np.inf).min(-1)  # (n, G)
    hi = np.where(rays_ok, position, -np.inf).max(-1)
    lo = np.where(closed_group[None], 0.0, lo)  # a ring: its whole length
    hi = np.where(closed_group[None], 1.0, hi)
    frac = np.linspace(0.0, 1.0, num_points)
    target = lo[..., None] + (hi - lo)[..., None] * frac  # (n, G, P)
    vertex = np.abs(target[..., None] -
                    arc[:, None, None, :]).argmin(-1)  # (n, G, P)
    # slot k: the group's ray nearest to its vertex
    to_vertex = np.take_along_axis(dist, vertex[:, :, None, :], -1)
    slot_ray = to_vertex.argmin(2)  # (n, G, P)
    # slot_dist[n, g, k, j]: predicted point j to slot ray k
    slot_dist = np.take_along_axis(dist, slot_ray[..., None], 2)
    costs = []
    for table in tables:  # (S, P) orders: point j against slot table[s, j]
        picked = slot_dist[:, :, table, np.arange(num_points)]  # (n,G,S,P)
        costs.append(picked.mean(-1))
    open_cost, closed_cost = costs
    best_open, best_closed = open_cost.argmin(-1), closed_cost.argmin(-1)
    cost = np.where(closed_group[None],
                    np.take_along_axis(closed_cost, best_closed[..., None],
                                       -1)[..., 0],
                    np.take_along_axis(open_cost, best_open[..., None],
                                       -1)[..., 0])
    return cost, np.where(closed_group[None], best_closed, best_open)


def map_to_ray_cost(points: np.ndarray, groups: RayGroups,
                    closed_classes=(1, )):
    """Geometric Map-to-Ray cost of every (prediction, ray group) pair.

    Args:
        points (ndarray): (N, P, 3) predicted points, ego frame, metres.
        groups (RayGroups): G ray groups, same frame, each with at least
            one ray (as :meth:`RayGroups.from_rays` makes them).
        closed_classes (Sequence[int]): classes whose groups are closed
            rings (cyclic shifts; the others have two orders).

    Returns:
        tuple: ``cost`` (N, G) float64, metres (mean L1 over the P points
        in the best order), and ``order`` (N, G) int64, that order's row
        in :func:`permutation_indices`' open or closed table.
    """
    points = np.asarray(points, np.float64)
    num, num_points = points.shape[:2]
    if num == 0 or len(groups) == 0:
        return np.zeros((num, len(groups))), np.zeros((num, len(groups)),
                                                      np.int64)
    tables = permutation_indices(num_points)
    closed_group = np.isin(groups.labels, closed_classes)
    per_prediction = groups.valid.size * num_points
    step = max(1, _CHUNK // per_prediction)
    parts = [_chunk_cost(points[s:s + step], groups, closed_group, tables)
             for s in range(0, num, step)]
    return (np.concatenate([c for c, _ in parts]),
            np.concatenate([o for _, o in parts]))
