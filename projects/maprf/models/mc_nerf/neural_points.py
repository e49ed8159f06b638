"""NeuralPoints: a batch of frames' map predictions as neural points
(positions and features), the MC-NeRF's conditions."""
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import torch

from ...structures import MapPrediction
from .map_field import MapField

__all__ = ['NeuralPoints', 'make_neural_points']


@dataclass
class NeuralPoints:
    """The neural points of B frames, frame after frame.

    Attributes:
        positions (Tensor): (Np, 3) p_i, each in its frame's ego frame,
            metres (differentiable through F1).
        features (Tensor): (Np, F) f_i.
        frames (Tensor): (Np,) int64 the frame (batch index) of each point,
            ascending.
        elements (Tensor): (Np,) int64 the element (row of the frame's
            prediction) each point comes from.
        num_frames (int): B.
    """

    positions: torch.Tensor
    features: torch.Tensor
    frames: torch.Tensor
    elements: torch.Tensor
    num_frames: int

    def __len__(self) -> int:
        return len(self.frames)


def make_neural_points(field: MapField,
                       predictions: Sequence[MapPrediction],
                       device=None) -> NeuralPoints:
    """Neural points of B frames' (kept) predictions (Eq. 3).

    Args:
        field (MapField): the MC-NeRF's field (F1, F2).
        predictions (Sequence[MapPrediction]): the B frames' elements with
            ``instance_features``; a frame may have none.
        device (torch.device, optional): default the field's.

    Returns:
        NeuralPoints

    Raises:
        ValueError: a frame with elements has no instance features, naming
            it.
    """
    device = device or next(field.parameters()).device
    points, features, frames, elements = [], [], [], []
    for index, prediction in enumerate(predictions):
        count = len(prediction.elements)
        if not count:
            continue
        if prediction.instance_features is None:
            raise ValueError(f'{prediction.token}: the MC-NeRF needs the '
                             'instance features of its predictions')
        points.append(prediction.elements.points)
        features.append(prediction.instance_features)
        per = prediction.elements.num_points
        frames.append(np.full(count * per, index))
        elements.append(np.repeat(np.arange(count), per))
    if not points:
        dims = field.f2[-1].out_features
        return NeuralPoints(torch.zeros(0, 3, device=device),
                            torch.zeros(0, dims, device=device),
                            torch.zeros(0, dtype=torch.long, device=device),
                            torch.zeros(0, dtype=torch.long, device=device),
                            len(predictions))
    positions, point_features = field.neural_points(
        torch.as_tensor(np.concatenate(points), dtype=torch.float32,
                        device=device),
        torch.as_tensor(np.concatenate(features), dtype=torch.float32,
                        device=device))
    return NeuralPoints(
        positions.reshape(-1, 3),
        point_features.reshape(-1, point_features.shape[-1]),
        torch.as_tensor(np.concatenate(frames), device=device),
        torch.as_tensor(np.concatenate(elements), device=device),
        len(predictions))
