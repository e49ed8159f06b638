"""MapPrediction: a model's map elements for one frame."""
from dataclasses import dataclass

from .map_elements import MapElements

__all__ = ['MapPrediction']


@dataclass
class MapPrediction:
    """What a map model predicts for one frame, and what metrics consume.

    Attributes:
        token (str): the frame's token, ``<scene>/<frame index>``.
        elements (MapElements): predicted elements with ``scores``, ego
            frame, metres.
    """

    token: str
    elements: MapElements
