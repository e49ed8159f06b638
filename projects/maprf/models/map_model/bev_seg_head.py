"""BEVSegHead: the auxiliary BEV segmentation of the label set's
elements."""
from typing import Dict, Optional, Sequence

import numpy as np
import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS
from ...structures import MAP_CLASSES, MapElements, rasterize_bev
from .seg_losses import segmentation_bce

__all__ = ['BEVSegHead']


@MODELS.register_module()
class BEVSegHead(BaseModule):
    """A convolution head on the BEV features, supervised with the label
    elements rasterized into the grid (MapTRv2's auxiliary BEV loss).

    Args:
        in_channels (int): BEV channels.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        merge_classes (bool): one mask for all classes (MapTRv2) instead
            of one per class.
        thickness (int): rasterized line width, cells.
        fill_classes (Sequence[int]): classes rasterized as filled rings.
        pos_weight (float): BCE weight of positive cells.
        loss_weight (float): weight of the loss.
    """

    def __init__(self,
                 in_channels: int = 256,
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 merge_classes: bool = True,
                 thickness: int = 3,
                 fill_classes: Sequence[int] = (),
                 pos_weight: float = 4.0,
                 loss_weight: float = 1.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        self.pc_range = tuple(pc_range)
        self.merge_classes = merge_classes
        self.thickness, self.fill_classes = thickness, tuple(fill_classes)
        self.pos_weight, self.loss_weight = pos_weight, loss_weight
        out = 1 if merge_classes else len(MAP_CLASSES)
        self.conv = nn.Sequential(
            nn.Conv2d(in_channels, in_channels, 3, padding=1),
            nn.ReLU(inplace=True), nn.Conv2d(in_channels, out, 1))

    def forward(self, bev: torch.Tensor) -> torch.Tensor:
        """(B, C, H, W) BEV features -> (B, 1 or 3, H, W) logits."""
        return self.conv(bev)

    def targets(self, labels3d: Sequence[MapElements],
                size: Sequence[int]) -> torch.Tensor:
        """(B, 1 or 3, H, W) float masks of the label elements."""
        masks = np.stack([
            rasterize_bev(e, self.pc_range, size, self.thickness,
                          self.fill_classes)[:len(MAP_CLASSES)]
            for e in labels3d])
        if self.merge_classes:
            masks = masks.max(1, keepdims=True)
        return torch.from_numpy(masks).float()

    def loss(self, logits: torch.Tensor,
             labels3d: Sequence[MapElements]) -> Dict[str, torch.Tensor]:
        """Args:
            logits (Tensor): (B, 1 or 3, H, W) the head's output.
            labels3d (Sequence[MapElements]): B frames' label elements.

        Returns:
            dict: ``loss_bev_seg``.
        """
        target = self.targets(labels3d, logits.shape[-2:]).to(logits.device)
        return dict(loss_bev_seg=self.loss_weight * segmentation_bce(
            logits, target, self.pos_weight))
