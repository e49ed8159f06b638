"""MapSample: one frame as a map model reads it (cameras, labels)."""
from dataclasses import dataclass
from typing import Optional

import torch

from .map_elements import MapElements

__all__ = ['MapSample']


@dataclass
class MapSample:
    """The model-side view of a frame, made by :class:`PackMapInputs`;
    the images travel beside it as the batch ``inputs``.

    Attributes:
        token (str): the frame's token.
        K (Tensor): (N, 3, 3) float32 intrinsics of the N cameras, pixels
            of the packed images.
        cam2ego (Tensor): (N, 4, 4) float32 camera to ego transforms.
        image_size (tuple[int, int]): (H, W) of the packed images, pixels.
        labels3d (MapElements, optional): the label set's elements, ego
            frame, metres (None: the dataset has no label set).
        semantic (Tensor, optional): (N, H', W') uint8 2D class labels of
            the cameras (255 none), when the dataset loads them: the
            images' field of view at the labels' own resolution (e.g. the
            cameras' native one, larger than ``image_size``).
    """

    token: str
    K: torch.Tensor
    cam2ego: torch.Tensor
    image_size: tuple
    labels3d: Optional[MapElements] = None
    semantic: Optional[torch.Tensor] = None
