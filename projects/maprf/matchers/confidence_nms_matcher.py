"""ConfidenceNMSMatcher: confidence threshold and non-maximum suppression
(the paper's first alternative to Map-to-Ray Matching, Table V)."""
from typing import Optional

import numpy as np

from ..registry import MATCHERS
from ..structures import (AuxiliaryViews, InstanceMatches, LabelledRays,
                          MapElements, MapPrediction)
from .base_matcher import BaseMatcher

__all__ = ['ConfidenceNMSMatcher']


def _pairwise_chamfer(points: np.ndarray) -> np.ndarray:
    """(N, P, D) elements -> (N, N) symmetric Chamfer distances (mean of
    the two directed mean nearest-point distances), metres."""
    gaps = np.linalg.norm(points[:, None, :, None] - points[None, :, None],
                          axis=-1)  # (N, N, P, P)
    return (gaps.min(-1).mean(-1) + gaps.min(-2).mean(-1)) / 2


@MATCHERS.register_module()
class ConfidenceNMSMatcher(BaseMatcher):
    """Keeps the predictions scored at least ``score_threshold``, then,
    most confident first, drops every one within ``nms_distance``
    (Chamfer, over all coordinates) of a kept one of the same class. The
    2D labels are not used.

    Args:
        score_threshold (float): the least score kept.
        nms_distance (float): the suppression radius, metres.
    """

    def __init__(self, score_threshold: float = 0.3,
                 nms_distance: float = 1.0):
        self.score_threshold = score_threshold
        self.nms_distance = nms_distance

    def settings(self) -> dict:
        """The matcher's settings (for provenance)."""
        return dict(matcher='ConfidenceNMSMatcher',
                    score_threshold=self.score_threshold,
                    nms_distance=self.nms_distance)

    def match(self, prediction: MapPrediction, rays: LabelledRays,
              labels: Optional[MapElements] = None,
              views: Optional[AuxiliaryViews] = None) -> InstanceMatches:
        """Thresholds and suppresses one frame's predictions.

        Args:
            prediction (MapPrediction): the frame's predictions.
            rays (LabelledRays): unused.
            labels (MapElements, optional): unused.
            views (AuxiliaryViews, optional): unused.

        Returns:
            InstanceMatches: kept elements, most confident first, their
            costs ``1 - score``; no instances or targets.
        """
        elements = prediction.elements
        order = np.flatnonzero(elements.scores >= self.score_threshold)
        order = order[np.argsort(-elements.scores[order], kind='stable')]
        near = _pairwise_chamfer(elements.points[order]) < self.nms_distance
        near &= elements.labels[order][:, None] == elements.labels[order]
        suppressed = np.zeros(len(order), bool)
        for i in range(len(order)):  # greedy, one element at a time
            if not suppressed[i]:
                suppressed[i + 1:] |= near[i, i + 1:]
        kept = order[~suppressed]
        return InstanceMatches.kept_only(prediction.token, len(elements),
                                         kept, 1 - elements.scores[kept])
