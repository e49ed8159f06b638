"""HierarchicalMatcher: MapTR's hierarchical matching of predictions to
the previous round's label set (the paper's second alternative to
Map-to-Ray Matching, Table V)."""
from typing import Optional, Sequence

import numpy as np

from ..registry import MATCHERS
from ..structures import (MAP_CLASSES, NO_INSTANCE, AuxiliaryViews,
                          InstanceMatches, LabelledRays, MapElements,
                          MapPrediction, permute_points)
from .assignment import focal_class_cost, gated_matches
from .base_matcher import BaseMatcher

__all__ = ['HierarchicalMatcher']


@MATCHERS.register_module()
class HierarchicalMatcher(BaseMatcher):
    """Instance level: a Hungarian assignment of predictions to the frame's
    label-set elements on ``class_weight`` x focal class cost +
    ``points_weight`` x point cost; point level: the point cost is the mean
    L1 distance (metres, over x, y, z) between the predicted points and the
    label element's points in its best permutation-equivalent order (two
    for a line, the cyclic shifts of a ring), whose index is the match's
    ``orders``. A matched pair is kept if its point cost is at most
    ``max_points_cost``. The 2D labels are not used.

    Args:
        class_weight (float): weight of the focal class cost.
        points_weight (float): weight of the point cost (per metre).
        max_points_cost (float): the gate, metres (unweighted).
        min_score (float): predictions below this score are not matched.
        closed_classes (Sequence[int]): classes of closed rings.
        alpha (float): focal alpha.
        gamma (float): focal gamma.
    """

    needs_labels = True

    def __init__(self,
                 class_weight: float = 2.0,
                 points_weight: float = 1.0,
                 max_points_cost: float = 1.5,
                 min_score: float = 0.1,
                 closed_classes: Sequence[int] = (
                     MAP_CLASSES.index('ped_crossing'), ),
                 alpha: float = 0.25,
                 gamma: float = 2.0):
        self.class_weight = class_weight
        self.points_weight = points_weight
        self.max_points_cost = max_points_cost
        self.min_score = min_score
        self.closed_classes = tuple(int(c) for c in closed_classes)
        self.alpha = alpha
        self.gamma = gamma

    def settings(self) -> dict:
        """The matcher's settings (for provenance)."""
        return dict(matcher='HierarchicalMatcher',
                    class_weight=self.class_weight,
                    points_weight=self.points_weight,
                    max_points_cost=self.max_points_cost,
                    min_score=self.min_score,
                    closed_classes=list(self.closed_classes),
                    alpha=self.alpha, gamma=self.gamma)

    def match(self, prediction: MapPrediction, rays: LabelledRays,
              labels: Optional[MapElements] = None,
              views: Optional[AuxiliaryViews] = None) -> InstanceMatches:
        """Matches one frame's predictions to its label-set elements.

        Args:
            prediction (MapPrediction): the frame's predictions.
            rays (LabelledRays): unused.
            labels (MapElements, optional): the frame's elements in the
                previous round's label set, with the predictions' point
                count and dimensions; required.
            views (AuxiliaryViews, optional): unused.

        Returns:
            InstanceMatches: ``targets`` the label elements' indices.

        Raises:
            ValueError: no labels, or labels of another shape; a NaN
                cost (naming the frame).
        """
        elements = prediction.elements
        if labels is None:
            raise ValueError(f'{prediction.token}: HierarchicalMatcher '
                             "matches against the frame's label-set "
                             'elements, and got none')
        if len(labels) and labels.points.shape[1:] != \
                elements.points.shape[1:]:
            raise ValueError(
                f'{prediction.token}: label elements of shape '
                f'{labels.points.shape[1:]} against predictions of shape '
                f'{elements.points.shape[1:]}')
        candidates = np.flatnonzero(elements.scores >= self.min_score)
        if not len(candidates) or not len(labels):
            return InstanceMatches.empty(prediction.token, len(elements))
        orders, valid = permute_points(
            labels.points, np.isin(labels.labels, self.closed_classes))
        gaps = np.abs(elements.points[candidates][:, None, None] -
                      orders[None]).sum(-1).mean(-1)  # (N, G, S)
        gaps = np.where(valid[None], gaps, np.inf)
        order = gaps.argmin(-1)
        points = np.take_along_axis(gaps, order[..., None], -1)[..., 0]
        classes = self.class_weight * focal_class_cost(
            elements.scores[candidates], elements.labels[candidates],
            labels.labels, self.alpha, self.gamma)
        return gated_matches(prediction.token, len(elements), candidates,
                             classes, points, order, np.arange(len(labels)),
                             np.full(len(labels), NO_INSTANCE),
                             self.points_weight, self.max_points_cost,
                             'HierarchicalMatcher')
