"""Map model losses (pure functions): sigmoid focal classification, point
L1 on normalized coordinates, and the direction cosine loss of MapTR."""
from typing import Optional, Sequence

import torch

from .matching_costs import normalize_points

__all__ = ['sigmoid_focal_loss', 'points_l1_loss', 'direction_cosine_loss']


def sigmoid_focal_loss(logits: torch.Tensor, labels: torch.Tensor,
                       alpha: float = 0.25, gamma: float = 2.0,
                       avg_factor: Optional[float] = None) -> torch.Tensor:
    """Sigmoid focal loss over all queries and classes.

    Args:
        logits (Tensor): (Q, C) class logits.
        labels (Tensor): (Q,) int64 target classes, C for background.
        alpha (float): focal alpha.
        gamma (float): focal gamma.
        avg_factor (float, optional): divisor of the summed loss (default:
            the number of foreground queries, at least 1).

    Returns:
        Tensor: () the loss.
    """
    num_classes = logits.shape[1]
    target = torch.nn.functional.one_hot(labels, num_classes + 1)[:, :-1]
    target = target.to(logits.dtype)
    prob = logits.sigmoid()
    ce = torch.nn.functional.binary_cross_entropy_with_logits(
        logits, target, reduction='none')
    p_t = prob * target + (1 - prob) * (1 - target)
    weight = alpha * target + (1 - alpha) * (1 - target)
    loss = (weight * (1 - p_t).pow(gamma) * ce).sum()
    if avg_factor is None:
        avg_factor = max(float((labels < num_classes).sum()), 1.0)
    return loss / avg_factor


def points_l1_loss(pred_points: torch.Tensor, gt_points: torch.Tensor,
                   pc_range: Sequence[float]) -> torch.Tensor:
    """Mean L1 distance of matched points, normalized to the range.

    Args:
        pred_points (Tensor): (K, P, D) matched predictions, ego frame,
            metres.
        gt_points (Tensor): (K, P, D) their targets in the matched order.
        pc_range (Sequence[float]): the perception range, metres.

    Returns:
        Tensor: () the loss (0 without matches, keeping the graph).
    """
    if len(pred_points) == 0:
        return pred_points.sum() * 0
    return (normalize_points(pred_points, pc_range) -
            normalize_points(gt_points, pc_range)).abs().sum(-1).mean()


def direction_cosine_loss(pred_points: torch.Tensor,
                          gt_points: torch.Tensor,
                          eps: float = 1e-6) -> torch.Tensor:
    """One minus the cosine between predicted and target segment
    directions, averaged over segments (MapTR's ``PtsDirCosLoss``).

    Args:
        pred_points (Tensor): (K, P, D) matched predictions.
        gt_points (Tensor): (K, P, D) their targets in the matched order.
        eps (float): norm floor for zero-length segments.

    Returns:
        Tensor: () the loss (0 without matches, keeping the graph).
    """
    if len(pred_points) == 0:
        return pred_points.sum() * 0
    pred_dir = pred_points[:, 1:] - pred_points[:, :-1]
    gt_dir = gt_points[:, 1:] - gt_points[:, :-1]
    cosine = torch.nn.functional.cosine_similarity(pred_dir, gt_dir, dim=-1,
                                                   eps=eps)
    return (1 - cosine).mean()
