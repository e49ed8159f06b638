"""Segmentation targets and the weighted BCE of the auxiliary
segmentation heads (pure functions)."""
from typing import Sequence

import torch
import torch.nn.functional as F

__all__ = ['segmentation_bce', 'class_masks']


def class_masks(semantic: torch.Tensor, num_classes: int,
                size: Sequence[int], merge: bool) -> torch.Tensor:
    """Per-class masks of 2D class labels, max-pooled to a feature grid
    (a thin line marks every cell it crosses).

    Args:
        semantic (Tensor): (B, H, W) uint8 class ids (others: none).
        num_classes (int): classes C.
        size (Sequence[int]): (h, w) of the grid.
        merge (bool): one channel for all classes.

    Returns:
        Tensor: (B, 1 or C, h, w) float 0/1 masks.
    """
    classes = torch.arange(num_classes, device=semantic.device)
    masks = (semantic.long()[:, None] == classes[:, None, None]).float()
    if merge:
        masks = masks.amax(1, keepdim=True)
    return F.adaptive_max_pool2d(masks, tuple(size))


def segmentation_bce(logits: torch.Tensor, target: torch.Tensor,
                     pos_weight: float = 1.0) -> torch.Tensor:
    """Mean binary cross-entropy with a weight on the positives.

    Args:
        logits (Tensor): (...) logits.
        target (Tensor): (...) 0/1 targets.
        pos_weight (float): weight of the positive term.

    Returns:
        Tensor: () the loss.
    """
    return F.binary_cross_entropy_with_logits(
        logits, target, pos_weight=logits.new_tensor(pos_weight))
