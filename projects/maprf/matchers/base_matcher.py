"""BaseMatcher: what every matcher (which predictions to keep as the
MC-NeRF's conditions) has in common."""
from abc import ABCMeta, abstractmethod
from typing import Optional

from ..structures import (AuxiliaryViews, InstanceMatches, LabelledRays,
                          MapElements, MapPrediction)

__all__ = ['BaseMatcher']


class BaseMatcher(metaclass=ABCMeta):
    """Chooses the predictions of a frame that condition the MC-NeRF, from
    what a weakly supervised round may read: the predictions themselves,
    the frame's labelled rays (2D labels), its auxiliary frames' labelled
    rays and poses, and the previous round's label set; never a 3D map.

    Subclasses implement :meth:`match` and :meth:`settings`.
    """

    #: whether :meth:`match` needs the frame's label-set elements
    needs_labels: bool = False
    #: whether :meth:`match` uses the frame's auxiliary views
    needs_views: bool = False

    @abstractmethod
    def settings(self) -> dict:
        """The matcher's settings, JSON-ready (recorded as provenance)."""

    @abstractmethod
    def match(self, prediction: MapPrediction, rays: LabelledRays,
              labels: Optional[MapElements] = None,
              views: Optional[AuxiliaryViews] = None) -> InstanceMatches:
        """Matches one frame's predictions.

        Args:
            prediction (MapPrediction): the frame's predicted elements
                (scores, (N, P, 3) points, ego frame, metres).
            rays (LabelledRays): the labelled rays of the frame's cameras,
                in its ego frame (rays of other frames, ``frames > 0``,
                are ignored).
            labels (MapElements, optional): the frame's elements in the
                previous round's label set (ego frame, metres), for the
                matchers that use them.
            views (AuxiliaryViews, optional): the labelled rays and poses
                of the frame's auxiliary frames, for the matchers that use
                them (``needs_views``).

        Returns:
            InstanceMatches
        """
