"""ToyMapModel: an MLP that reads a toy frame's description and predicts
its three map elements (see :class:`ToyMapDataset`)."""
import numpy as np
import torch
import torch.nn.functional as F
from mmengine.model import BaseModel
from torch import nn

from ..registry import MODELS
from ..structures import MapElements, MapPrediction

__all__ = ['ToyMapModel']


@MODELS.register_module()
class ToyMapModel(BaseModel):
    """One slot per class: points regressed with L1, and a confidence that
    predicts the slot's own error (score = exp(-predicted error)).

    Args:
        in_features (int): length of a frame's description.
        hidden (int): hidden width.
        num_classes (int): slots, one per class.
        num_points (int): points per element, P.
        point_scale (tuple[float]): metres per unit of output, x, y, z.
    """

    def __init__(self,
                 in_features: int = 12,
                 hidden: int = 128,
                 num_classes: int = 3,
                 num_points: int = 20,
                 point_scale=(30.0, 15.0, 2.0),
                 init_cfg=None):
        super().__init__(init_cfg=init_cfg)
        self.num_classes, self.num_points = num_classes, num_points
        self.mlp = nn.Sequential(
            nn.Linear(in_features, hidden), nn.ReLU(),
            nn.Linear(hidden, hidden), nn.ReLU(),
            nn.Linear(hidden, num_classes * (num_points * 3 + 1)))
        self.register_buffer('point_scale', torch.tensor(point_scale))

    def _heads(self, inputs):
        """(B, F) -> points (B, C, P, 3) metres, log error (B, C)."""
        out = self.mlp(inputs).view(len(inputs), self.num_classes, -1)
        points = out[..., :-1].reshape(len(inputs), self.num_classes,
                                       self.num_points, 3)
        return points * self.point_scale, out[..., -1]

    def forward(self, inputs, data_samples=None, mode='tensor'):
        """Args:
            inputs (list[Tensor]): B descriptions (F,).
            data_samples (dict): ``token`` (B str) and, for ``loss``,
                ``labels3d`` (B MapElements, one element per class).
            mode (str): 'loss', 'predict' or 'tensor'.
        """
        points, log_error = self._heads(torch.stack(inputs))
        if mode == 'tensor':
            return points, log_error
        if mode == 'loss':
            target = torch.stack([
                torch.as_tensor(e.points[np.argsort(e.labels)],
                                dtype=points.dtype)
                for e in data_samples['labels3d']
            ]).to(points.device)
            error = (points - target).abs().mean(dim=(2, 3))
            return dict(
                loss_points=error.mean(),
                loss_confidence=F.smooth_l1_loss(
                    log_error, error.detach().clamp_min(1e-3).log()))
        labels = np.arange(self.num_classes)
        return [
            MapPrediction(
                token,
                MapElements(labels, p.detach().cpu().double().numpy(),
                            (-e.detach().exp()).exp().cpu().numpy()))
            for token, p, e in zip(data_samples['token'], points, log_error)
        ]
