"""Matching costs between map queries and GT elements (pure functions, no
state): MapTR's focal classification cost and its ordered-points L1 cost
over permutation-equivalent GT orders."""
from typing import Sequence, Tuple

import torch

__all__ = ['focal_cost', 'ordered_points_l1_cost', 'normalize_points']


def focal_cost(logits: torch.Tensor, gt_labels: torch.Tensor,
               alpha: float = 0.25, gamma: float = 2.0,
               eps: float = 1e-12) -> torch.Tensor:
    """Sigmoid focal classification cost (as mmdet's ``FocalLossCost``).

    Args:
        logits (Tensor): (Q, C) class logits of the queries.
        gt_labels (Tensor): (G,) int64 class ids of the GT elements.
        alpha (float): focal alpha.
        gamma (float): focal gamma.
        eps (float): log floor.

    Returns:
        Tensor: (Q, G) cost, lower is a better match.
    """
    prob = logits.sigmoid()
    neg = -(1 - prob + eps).log() * (1 - alpha) * prob.pow(gamma)
    pos = -(prob + eps).log() * alpha * (1 - prob).pow(gamma)
    return pos[:, gt_labels] - neg[:, gt_labels]


def normalize_points(points: torch.Tensor,
                     pc_range: Sequence[float]) -> torch.Tensor:
    """Points scaled to [0, 1] over the perception range, per axis.

    Args:
        points (Tensor): (..., D) points, ego frame, metres; D is 2 (x, y)
            or 3 (x, y, z).
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.

    Returns:
        Tensor: (..., D) normalized points.
    """
    dims = points.shape[-1]
    low = points.new_tensor(pc_range[:3])[:dims]
    high = points.new_tensor(pc_range[3:])[:dims]
    return (points - low) / (high - low)


def ordered_points_l1_cost(pred_points: torch.Tensor,
                           gt_orders: torch.Tensor,
                           gt_valid: torch.Tensor
                           ) -> Tuple[torch.Tensor, torch.Tensor]:
    """L1 distance between each query's points and each GT element in its
    cheapest equivalent order.

    Args:
        pred_points (Tensor): (Q, P, D) normalized query points.
        gt_orders (Tensor): (G, S, P, D) normalized GT points in each of
            their S equivalent orders (see
            :func:`projects.maprf.structures.permute_points`).
        gt_valid (Tensor): (G, S) bool, False on padding orders.

    Returns:
        tuple: ``cost`` (Q, G), the summed L1 over the P x D coordinates of
        the cheapest order, and ``order`` (Q, G) int64, that order's index.
    """
    num_gt, slots = gt_orders.shape[:2]
    flat_pred = pred_points.flatten(1)
    flat_gt = gt_orders.flatten(2).reshape(num_gt * slots, -1)
    cost = torch.cdist(flat_pred, flat_gt, p=1).view(-1, num_gt, slots)
    cost = cost.masked_fill(~gt_valid[None], float('inf'))
    cost, order = cost.min(dim=2)
    return cost, order
