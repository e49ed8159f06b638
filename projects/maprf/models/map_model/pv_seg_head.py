"""PVSegHead: the auxiliary perspective-view segmentation, supervised by
the 2D labels."""
from typing import Dict, Optional, Sequence

import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS
from ...structures import MAP_CLASSES
from .seg_losses import class_masks, segmentation_bce

__all__ = ['PVSegHead']


@MODELS.register_module()
class PVSegHead(BaseModule):
    """A convolution head on each camera's features, supervised by the 2D
    class labels resampled to the feature grid (a cell is positive where a
    labelled pixel's centre falls in it, whatever the labels' resolution;
    MapTRv2's PV loss, here the weak 2D labels themselves).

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

    def loss(self, logits: torch.Tensor, semantic: torch.Tensor,
             image_size: Sequence[int],
             input_size: Sequence[int]) -> Dict[str, torch.Tensor]:
        """Args:
            logits (Tensor): (B, N, 1 or 3, h, w) the head's output; the
                (h, w) feature cells tile the padded input images.
            semantic (Tensor): (B, N, H', W') uint8 2D class labels (255
                none) of the images' field of view, at the labels' own
                resolution (e.g. 3 x the images', or the cameras' native).
            image_size (Sequence[int]): (H, W) of the images, pixels.
            input_size (Sequence[int]): (H_pad, W_pad) of the images padded
                at the bottom and right (the data preprocessor), pixels.

        Returns:
            dict: ``loss_pv_seg``.
        """
        feat_h, feat_w = logits.shape[-2:]
        label_h, label_w = semantic.shape[-2:]
        # a feature cell in label pixels: padded-image stride x label scale
        cell = (input_size[0] / feat_h * label_h / image_size[0],
                input_size[1] / feat_w * label_w / image_size[1])
        target = class_masks(semantic.flatten(0, 1), len(MAP_CLASSES),
                             (feat_h, feat_w), self.merge_classes, cell)
        return dict(loss_pv_seg=self.loss_weight * segmentation_bce(
            logits.flatten(0, 1), target, self.pos_weight))
