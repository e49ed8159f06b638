"""Segmentation targets and the weighted BCE of the auxiliary
segmentation heads (pure functions)."""
from typing import Sequence

import torch
import torch.nn.functional as F

__all__ = ['segmentation_bce', 'class_masks']


def class_masks(semantic: torch.Tensor, num_classes: int,
                size: Sequence[int], merge: bool,
                cell: Sequence[float]) -> torch.Tensor:
    """Per-class masks of 2D class labels on a feature grid: a cell is set
    where the centre of a pixel of that class falls in it (a thin line
    marks every cell it crosses).

    Args:
        semantic (Tensor): (B, H, W) uint8 class ids (others: none).
        num_classes (int): classes C.
        size (Sequence[int]): (h, w) of the grid.
        merge (bool): one channel for all classes.
        cell (Sequence[float]): (height, width) of a grid cell in label
            pixels (cell (0, 0) starts at the labels' top left corner;
            pixels past the grid go to its last row or column).

    Returns:
        Tensor: (B, 1 or C, h, w) float 0/1 masks.
    """
    h, w = (int(v) for v in size)
    batch, rows, cols = torch.nonzero(semantic.long() < num_classes,
                                      as_tuple=True)
    channel = (torch.zeros_like(batch) if merge else
               semantic[batch, rows, cols].long())
    row = ((rows + 0.5) / cell[0]).long().clamp(max=h - 1)
    col = ((cols + 0.5) / cell[1]).long().clamp(max=w - 1)
    masks = semantic.new_zeros((semantic.shape[0],
                                1 if merge else num_classes, h, w),
                               dtype=torch.float32)
    masks[batch, channel, row, col] = 1.0
    return masks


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
