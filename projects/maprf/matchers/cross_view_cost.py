"""The cross-view cost of Map-to-Ray Matching: a matched prediction
measured in the frame's auxiliary frames against the rays of the same 2D
instance (instance ids are scene-wide), which catches what one frame's rays
cannot see: a prediction misplaced along its own rays (too far, too high).

How a view measures a pair (prediction k, instance m). The prediction,
moved into the view's ego frame with the poses
(:meth:`AuxiliaryViews.points_in`), is densified (each of its P - 1
segments cut into ``_SUBDIVISIONS`` equal pieces). Each densified point
is measured by the L1 distance to its nearest ray of the instance in the
view (its projection onto the half-ray, the frame's own distance,
:func:`point_ray_distances`; at most ``max_rays`` rays, evenly spaced over
the instance's pixels as :class:`RayGroups` keeps them). A point counts
only where the two are mutual: the point of the prediction nearest to
that ray lies within ``_MUTUAL`` metres of it along the prediction. The
view's cost is the mean over the counted points, metres; a view with
fewer than ``min_points`` counted points (or no ray of the instance: it
does not see it) does not vote.

So a view judges the part of the prediction it sees: a point beyond the
view's part of the element has the ray at that part's end as its nearest,
whose nearest point is that end, not it; and the rays of the instance's
other pieces (a road-boundary ring is one 2D instance, several clipped
elements) are no point's nearest. A prediction shorter than what the view
sees is not penalised, as in the frame's own cost.
"""
import numpy as np

from ..structures import AuxiliaryViews
from .ray_groups import RayGroups, paired_point_ray_distances

__all__ = ['cross_view_costs', 'mutual_costs']

#: Pieces each predicted segment is cut into: a 60 m boundary of 20 points
#: has 3.2 m segments, and its points then lie 0.4 m apart.
_SUBDIVISIONS = 8
#: How far along the prediction (metres) the point nearest to a point's
#: nearest ray may lie from it, for the point to count.
_MUTUAL = 1.0


def _densified(points: np.ndarray) -> np.ndarray:
    """(K, P, 3) -> (K, (P - 1) * S + 1, 3): each segment cut into S equal
    pieces (S = ``_SUBDIVISIONS``), the polyline's order kept."""
    steps = np.arange(_SUBDIVISIONS) / _SUBDIVISIONS
    pieces = (points[:, :-1, None] +
              np.diff(points, axis=1)[:, :, None] * steps[:, None])
    return np.concatenate([pieces.reshape(len(points), -1, 3),
                           points[:, -1:]], axis=1)


def mutual_costs(points: np.ndarray, origins: np.ndarray,
                 directions: np.ndarray, valid: np.ndarray,
                 min_points: int) -> np.ndarray:
    """The cost of K predictions, each against its own ray set, over the
    points that are mutual with their nearest rays (see the module's
    description).

    Args:
        points (ndarray): (K, P, 3) predicted points, the rays' frame,
            metres.
        origins (ndarray): (K, R, 3) ray origins, same frame.
        directions (ndarray): (K, R, 3) unit directions.
        valid (ndarray): (K, R) bool, False on padding.
        min_points (int): the fewest counted (densified) points for a
            cost.

    Returns:
        ndarray: (K,) float64 mean L1 distance over the counted points,
        metres; NaN where fewer than ``min_points`` count.
    """
    dense = _densified(np.asarray(points, np.float64))
    dist = paired_point_ray_distances(dense, origins, directions)  # (K,R,D)
    dist = np.where(valid[..., None], dist, np.inf)
    arc = np.concatenate([np.zeros((len(dense), 1)), np.cumsum(
        np.linalg.norm(np.diff(dense, axis=1), axis=-1), axis=1)], axis=1)
    ray = dist.argmin(1)  # (K, D) each point's nearest ray
    back = np.take_along_axis(dist.argmin(2), ray, 1)  # its nearest point
    counted = np.abs(np.take_along_axis(arc, back, 1) - arc) <= _MUTUAL
    count = counted.sum(1)
    total = np.where(counted, dist.min(1), 0.0).sum(1)
    return np.where(count >= max(min_points, 1),
                    total / np.maximum(count, 1), np.nan)


def cross_view_costs(points: np.ndarray, instances: np.ndarray,
                     views: AuxiliaryViews, max_rays: int = 512,
                     min_points: int = 8) -> np.ndarray:
    """The cost of K matched predictions in each auxiliary view, against
    the rays of the instance each explains.

    Args:
        points (ndarray): (K, P, 3) predicted points, the reference
            frame's ego frame, metres.
        instances (ndarray): (K,) int64 the 2D instance id each explains.
        views (AuxiliaryViews): the frame's A auxiliary views.
        max_rays (int): R, rays kept per instance and view.
        min_points (int): the fewest counted points for a view to vote.

    Returns:
        ndarray: (K, A) float64 metres (:func:`mutual_costs`), NaN
        where the view does not vote.
    """
    instances = np.asarray(instances, np.int64)
    out = np.full((len(instances), len(views)), np.nan)
    for view, rays in enumerate(views.rays):
        groups = RayGroups.from_rays(rays, max_rays)
        if not len(groups) or not len(instances):
            continue
        col = np.minimum(np.searchsorted(groups.instances, instances),
                         len(groups) - 1)
        seen = groups.instances[col] == instances
        if not seen.any():
            continue
        cols = col[seen]
        out[seen, view] = mutual_costs(
            views.points_in(view, points[seen]), groups.origins[cols],
            groups.directions[cols], groups.valid[cols], min_points)
    return out
