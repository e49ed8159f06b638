"""MapPrediction: a model's map elements for one frame."""
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .map_elements import MapElements

__all__ = ['MapPrediction']


@dataclass
class MapPrediction:
    """What a map model predicts for one frame, and what metrics consume.

    Attributes:
        token (str): the frame's token, ``<scene>/<frame index>``.
        elements (MapElements): predicted elements with ``scores``, ego
            frame, metres.
        instance_features (ndarray, optional): (N, C) float32, per element
            the instance query of the decoder's last layer that predicted
            it (what the MC-NeRF's neural points are made from); None
            where the model does not return them.
    """

    token: str
    elements: MapElements
    instance_features: Optional[np.ndarray] = None

    def __post_init__(self):
        if self.instance_features is None:
            return
        self.instance_features = np.asarray(self.instance_features,
                                            np.float32)
        if (self.instance_features.ndim != 2
                or len(self.instance_features) != len(self.elements)):
            raise ValueError(
                f'{self.token}: instance_features must be (N, C) for the '
                f'{len(self.elements)} elements, got shape '
                f'{self.instance_features.shape}')

    def __getitem__(self, index) -> 'MapPrediction':
        """The prediction of the elements selected by an index array,
        slice or boolean mask (their features with them)."""
        return MapPrediction(
            self.token, self.elements[index],
            None if self.instance_features is None else
            self.instance_features[index])
