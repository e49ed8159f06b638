"""PVSegHead: the auxiliary perspective-view segmentation, supervised by
the 2D labels."""
from typing import Dict, Optional

import torch
import torch.nn.functional as F
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS
from ...structures import MAP_CLASSES, NO_CLASS
from .seg_losses import class_masks, segmentation_bce

__all__ = ['PVSegHead']


@MODELS.register_module()
class PVSegHead(BaseModule):
    """A convolution head on each camera's features, supervised by the 2D
    class labels max-pooled to the feature grid (MapTRv2's PV loss; here
    the weak 2D labels themselves).

    Args:
        in_channels (int): feature channels.
        merge_classes (bool): one mask for all classes.
        pos_weight (float): BCE weight of positive cells.
        loss_weight (float): weight of the loss.
    """

    def __init__(self,
                 in_channels: int = 256,
                 merge_classes: bool = True,
                 pos_weight: float = 1.0,
                 loss_weight: float = 2.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        self.merge_classes = merge_classes
        self.pos_weight, self.loss_weight = pos_weight, loss_weight
        out = 1 if merge_classes else len(MAP_CLASSES)
        self.conv = nn.Sequential(
            nn.Conv2d(in_channels, in_channels, 3, padding=1),
            nn.ReLU(inplace=True), nn.Conv2d(in_channels, out, 1))

    def forward(self, feats: torch.Tensor) -> torch.Tensor:
        """(B, N, C, h, w) camera features -> (B, N, 1 or 3, h, w)
        logits."""
        batch, cams = feats.shape[:2]
        out = self.conv(feats.flatten(0, 1))
        return out.view(batch, cams, *out.shape[1:])

    def loss(self, logits: torch.Tensor,
             semantic: torch.Tensor) -> Dict[str, torch.Tensor]:
        """Args:
            logits (Tensor): (B, N, 1 or 3, h, w) the head's output.
            semantic (Tensor): (B, N, H, W) uint8 2D class labels (255
                none).

        Returns:
            dict: ``loss_pv_seg``.
        """
        # pad the labels like the images (bottom, right) to whole cells
        feat_h, feat_w = logits.shape[-2:]
        height, width = semantic.shape[-2:]
        stride = max(-(-height // feat_h), -(-width // feat_w))
        semantic = F.pad(semantic, (0, feat_w * stride - width, 0,
                                    feat_h * stride - height),
                         value=NO_CLASS)
        target = class_masks(semantic.flatten(0, 1), len(MAP_CLASSES),
                             (feat_h, feat_w), self.merge_classes)
        return dict(loss_pv_seg=self.loss_weight * segmentation_bce(
            logits.flatten(0, 1), target, self.pos_weight))
