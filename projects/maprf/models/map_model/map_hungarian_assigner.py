"""MapHungarianAssigner: one-to-one matching of map queries to GT elements
(MapTR's hierarchical matching: a Hungarian assignment on the class cost
plus the point cost of each GT element's cheapest equivalent order)."""
from dataclasses import dataclass
from typing import Sequence

import torch
from scipy.optimize import linear_sum_assignment

from ...registry import TASK_UTILS
from ...structures import MAP_CLASSES, permute_points
from .matching_costs import (focal_cost, normalize_points,
                             ordered_points_l1_cost)

__all__ = ['MapAssignResult', 'MapHungarianAssigner']


@dataclass
class MapAssignResult:
    """Which query predicts which GT element, and in which point order.

    Attributes:
        pred_index (Tensor): (K,) int64 matched query indices.
        gt_index (Tensor): (K,) int64 their GT element indices.
        gt_points (Tensor): (K, P, D) the matched GT points in the order
            closest to the query (ego frame, metres): the point targets.
        num_preds (int): Q, queries.
        num_gts (int): G, GT elements (K = min(Q, G)).
    """

    pred_index: torch.Tensor
    gt_index: torch.Tensor
    gt_points: torch.Tensor
    num_preds: int
    num_gts: int


@TASK_UTILS.register_module()
class MapHungarianAssigner:
    """Hungarian assignment of map queries to GT elements.

    Args:
        cls_weight (float): weight of the focal class cost.
        pts_weight (float): weight of the ordered-points L1 cost (on points
            normalized to the perception range).
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        closed_classes (Sequence[int]): classes whose elements are closed
            rings (their equivalent orders are the cyclic shifts).
        alpha (float): focal alpha.
        gamma (float): focal gamma.
    """

    def __init__(self,
                 cls_weight: float = 2.0,
                 pts_weight: float = 5.0,
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 closed_classes: Sequence[int] = (
                     MAP_CLASSES.index('ped_crossing'), ),
                 alpha: float = 0.25,
                 gamma: float = 2.0):
        self.cls_weight = cls_weight
        self.pts_weight = pts_weight
        self.pc_range = tuple(float(v) for v in pc_range)
        self.closed_classes = tuple(closed_classes)
        self.alpha = alpha
        self.gamma = gamma

    def assign(self, logits: torch.Tensor, pred_points: torch.Tensor,
               gt_labels: torch.Tensor,
               gt_points: torch.Tensor) -> MapAssignResult:
        """Matches queries to GT elements.

        Args:
            logits (Tensor): (Q, C) class logits.
            pred_points (Tensor): (Q, P, D) predicted points, ego frame,
                metres.
            gt_labels (Tensor): (G,) int64 GT class ids.
            gt_points (Tensor): (G, P, D) GT points, ego frame, metres.

        Returns:
            MapAssignResult

        Raises:
            ValueError: a cost is NaN or infinite (NaN predictions), naming
                which.
        """
        num_preds, num_gts = len(logits), len(gt_labels)
        if num_gts == 0 or num_preds == 0:
            empty = torch.zeros(0, dtype=torch.long, device=logits.device)
            return MapAssignResult(empty, empty, gt_points[:0], num_preds,
                                   num_gts)
        closed = torch.isin(gt_labels, gt_labels.new_tensor(
            self.closed_classes))
        orders, valid = permute_points(gt_points, closed)
        with torch.no_grad():
            cls_cost = focal_cost(logits.detach().float(), gt_labels,
                                  self.alpha, self.gamma)
            pts_cost, order = ordered_points_l1_cost(
                normalize_points(pred_points.detach().float(), self.pc_range),
                normalize_points(orders.float(), self.pc_range), valid)
            for name, cost in (('class', cls_cost), ('points', pts_cost)):
                if not torch.isfinite(cost).all():
                    raise ValueError(
                        f'MapHungarianAssigner: the {name} cost has NaN or '
                        f'infinite entries ({num_preds} queries, {num_gts} '
                        f'GT elements); are the predictions NaN?')
            cost = self.cls_weight * cls_cost + self.pts_weight * pts_cost
        rows, cols = linear_sum_assignment(cost.cpu().numpy())
        pred_index = torch.as_tensor(rows, dtype=torch.long,
                                     device=logits.device)
        gt_index = torch.as_tensor(cols, dtype=torch.long,
                                   device=logits.device)
        best = order[pred_index, gt_index]
        return MapAssignResult(pred_index, gt_index,
                               orders[gt_index, best], num_preds, num_gts)
