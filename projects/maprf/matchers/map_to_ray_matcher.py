"""MapToRayMatcher: Map-to-Ray Matching (paper, Sec. III-C, Eq. 11-12)."""
from typing import Optional, Sequence

import numpy as np

from ..registry import MATCHERS
from ..structures import (MAP_CLASSES, AuxiliaryViews, InstanceMatches,
                          LabelledRays, MapElements, MapPrediction)
from .assignment import focal_class_cost, gated_matches, shared_matches
from .base_matcher import BaseMatcher
from .cross_view_cost import cross_view_costs
from .map_to_ray_cost import map_to_ray_cost
from .ray_groups import RayGroups

__all__ = ['MapToRayMatcher']


@MATCHERS.register_module()
class MapToRayMatcher(BaseMatcher):
    """Matches a frame's predictions to its 2D instances through their
    rays, and keeps the geometrically consistent ones.

    The 2D labels of the frame's cameras form one ray group per 2D
    instance (its class: the majority of its pixels). Each (prediction,
    group) pair costs ``class_weight`` x the focal class cost
    (:func:`focal_class_cost`) plus ``geometric_weight`` x the Map-to-Ray
    cost (:func:`map_to_ray_cost`: mean L1 distance in metres between the
    predicted points and their projections on the group's rays resampled
    along the prediction, best permutation-equivalent order); the
    Hungarian algorithm assigns predictions to groups one to one, and a
    matched pair is kept only if its geometric cost is at most
    ``max_geometric_cost`` (the gate: a prediction whose points stray from
    every ray of its instance is not a sound condition). The gate is
    geometric only: a kept element of another class still places neural
    points where its instance is, and the pseudo label's class comes from
    the 2D labels.

    The cross-view gate (optional, not in the paper): one frame's rays
    cannot see depth along them, so a prediction moved along its own rays
    (too far, too high) passes the gate above. With ``max_view_cost`` set,
    every kept pair is also measured in the frame's auxiliary frames
    against the rays of the same 2D instance (ids are scene-wide;
    :func:`cross_view_costs`: moved there with the poses, the mean L1
    distance, metres, from the prediction's points that the view sees to
    the instance's rays, ``fine_rays`` of them, else ``max_rays``), and
    dropped where a view's cost exceeds ``max_view_cost``; a view that
    does not see the instance (fewer than ``min_view_points`` of the
    densified prediction's points) does not vote, so an instance no
    auxiliary frame sees is judged by its own frame only.

    Args:
        class_weight (float): weight of the focal class cost.
        geometric_weight (float): weight of the geometric cost (per
            metre).
        max_geometric_cost (float): the gate, metres (unweighted).
        min_score (float): predictions below this score are not matched.
        max_rays (int): rays per group (evenly spaced over its pixels).
        fine_rays (int, optional): rays per group for the refined costs
            (None: no refinement).
        refine_below (float): pairs whose cost on ``max_rays`` is at most
            this are refined, metres.
        shared_classes (Sequence[int]): classes whose 2D instances may
            explain several predictions.
        closed_classes (Sequence[int]): classes of closed rings.
        alpha (float): focal alpha.
        gamma (float): focal gamma.
        max_view_cost (float, optional): the cross-view gate, metres
            (None: off, the paper's matcher).
        min_view_points (int): the fewest points of the densified
            prediction an auxiliary view must see to vote.
    """

    def __init__(self,
                 class_weight: float = 2.0,
                 geometric_weight: float = 1.0,
                 max_geometric_cost: float = 1.0,
                 min_score: float = 0.1,
                 max_rays: int = 64,
                 fine_rays: Optional[int] = 512,
                 refine_below: float = 3.0,
                 shared_classes: Sequence[int] = (
                     MAP_CLASSES.index('boundary'), ),
                 closed_classes: Sequence[int] = (
                     MAP_CLASSES.index('ped_crossing'), ),
                 alpha: float = 0.25,
                 gamma: float = 2.0,
                 max_view_cost: Optional[float] = None,
                 min_view_points: int = 8):
        if max_rays < 1 or max_geometric_cost <= 0:
            raise ValueError(f'max_rays must be >= 1 and max_geometric_cost '
                             f'> 0, got {max_rays} and {max_geometric_cost}')
        if fine_rays is not None and fine_rays < 1:
            raise ValueError(f'fine_rays must be >= 1 or None, got '
                             f'{fine_rays}')
        if max_view_cost is not None and max_view_cost <= 0:
            raise ValueError(f'max_view_cost must be > 0 or None, got '
                             f'{max_view_cost}')
        self.class_weight = class_weight
        self.geometric_weight = geometric_weight
        self.max_geometric_cost = max_geometric_cost
        self.min_score = min_score
        self.max_rays = max_rays
        self.fine_rays = fine_rays
        self.refine_below = refine_below
        self.shared_classes = tuple(int(c) for c in shared_classes)
        self.closed_classes = tuple(int(c) for c in closed_classes)
        self.alpha = alpha
        self.gamma = gamma
        self.max_view_cost = max_view_cost
        self.min_view_points = min_view_points
        self.needs_views = max_view_cost is not None

    def settings(self) -> dict:
        """The matcher's settings (for provenance; the cross-view gate's
        only where it is on, so the records of rounds without it still
        hold)."""
        out = dict(matcher='MapToRayMatcher',
                   class_weight=self.class_weight,
                   geometric_weight=self.geometric_weight,
                   max_geometric_cost=self.max_geometric_cost,
                   min_score=self.min_score, max_rays=self.max_rays,
                   fine_rays=self.fine_rays, refine_below=self.refine_below,
                   shared_classes=list(self.shared_classes),
                   closed_classes=list(self.closed_classes),
                   alpha=self.alpha, gamma=self.gamma)
        if self.needs_views:
            out.update(max_view_cost=self.max_view_cost,
                       min_view_points=self.min_view_points)
        return out

    def match(self, prediction: MapPrediction, rays: LabelledRays,
              labels: Optional[MapElements] = None,
              views: Optional[AuxiliaryViews] = None) -> InstanceMatches:
        """Matches one frame's predictions to its ray groups (see the
        class description).

        Args:
            prediction (MapPrediction): the frame's predictions.
            rays (LabelledRays): its labelled rays (frame 0 is used).
            labels (MapElements, optional): unused.
            views (AuxiliaryViews, optional): its auxiliary views, for the
                cross-view gate (None or none: the frame's own gate only).

        Returns:
            InstanceMatches: ``instances`` and ``targets`` the 2D instance
            ids, ``orders`` the best order of the slot rays.

        Raises:
            ValueError: a cost is NaN or infinite, naming the frame.
        """
        elements = prediction.elements
        candidates = np.flatnonzero(elements.scores >= self.min_score)
        groups = RayGroups.from_rays(rays, self.max_rays)
        if not len(candidates) or not len(groups):
            return InstanceMatches.empty(prediction.token, len(elements))
        if elements.dims != 3:
            raise ValueError(f'{prediction.token}: Map-to-Ray Matching '
                             'needs 3D predictions')
        points = elements.points[candidates]
        geometric, order = map_to_ray_cost(points, groups,
                                           self.closed_classes)
        if self.fine_rays is not None and self.fine_rays > self.max_rays:
            self._refine(points, rays, geometric, order)
        labels = elements.labels[candidates]
        classes = self.class_weight * focal_class_cost(
            elements.scores[candidates], labels, groups.labels, self.alpha,
            self.gamma)
        matches = gated_matches(prediction.token, len(elements), candidates,
                                classes, geometric, order, groups.instances,
                                groups.instances, self.geometric_weight,
                                self.max_geometric_cost, 'MapToRayMatcher')
        allowed = ((labels[:, None] == groups.labels[None])
                   & np.isin(groups.labels, self.shared_classes)[None])
        rows, cols = shared_matches(
            geometric, allowed, np.flatnonzero(np.isin(candidates,
                                                       matches.kept)),
            self.max_geometric_cost)
        if len(rows):
            weighted = self.geometric_weight * geometric[rows, cols]
            matches = InstanceMatches.concatenate([matches, InstanceMatches(
                prediction.token, len(elements), candidates[rows],
                groups.instances[cols], groups.instances[cols],
                order[rows, cols], classes[rows, cols] + weighted,
                classes[rows, cols], weighted)])
        if not self.needs_views or not views or not len(matches):
            return matches
        costs = cross_view_costs(elements.points[matches.kept],
                                 matches.instances, views,
                                 self.fine_rays or self.max_rays,
                                 self.min_view_points)
        return matches.subset(~(np.nan_to_num(costs) >
                                self.max_view_cost).any(1))

    def _refine(self, points, rays, geometric, order):
        """Costs again, in place, on ``fine_rays`` rays per group, the
        pairs whose cost is at most ``refine_below`` (group by group, only
        the predictions near each)."""
        near = geometric <= self.refine_below
        cols = np.flatnonzero(near.any(0))
        if not len(cols):
            return
        fine = RayGroups.from_rays(rays, self.fine_rays)
        for g in cols:
            rows = np.flatnonzero(near[:, g])
            count = int(fine.valid[g].sum())
            group = RayGroups(fine.instances[g:g + 1], fine.labels[g:g + 1],
                              fine.origins[g:g + 1, :count],
                              fine.directions[g:g + 1, :count],
                              fine.valid[g:g + 1, :count])
            cost, best = map_to_ray_cost(points[rows], group,
                                         self.closed_classes)
            geometric[rows, g] = cost[:, 0]
            order[rows, g] = best[:, 0]
