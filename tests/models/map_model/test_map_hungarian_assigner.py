"""The Hungarian assigner: optimal against brute force, ordered targets,
empty inputs, NaN predictions refused with a clear error."""
import itertools

import numpy as np
import pytest
import torch

from projects.maprf.models.map_model import (MapHungarianAssigner,
                                             focal_cost, normalize_points,
                                             ordered_points_l1_cost)
from projects.maprf.registry import TASK_UTILS
from projects.maprf.structures import permute_points

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def _scene(seed, queries=6, gts=4, points=20):
    gen = torch.Generator().manual_seed(seed)
    gt_points = torch.rand(gts, points, 3, generator=gen) * 20 - 10
    gt_labels = torch.randint(0, 3, (gts, ), generator=gen)
    pred_points = torch.rand(queries, points, 3, generator=gen) * 20 - 10
    logits = torch.randn(queries, 3, generator=gen)
    return logits, pred_points, gt_labels, gt_points


@pytest.mark.parametrize('seed', range(4))
def test_the_assignment_is_optimal(seed):
    logits, pred_points, gt_labels, gt_points = _scene(seed)
    assigner = TASK_UTILS.build(dict(type='MapHungarianAssigner'))
    result = assigner.assign(logits, pred_points, gt_labels, gt_points)
    orders, valid = permute_points(gt_points, gt_labels == 1)
    pts, _ = ordered_points_l1_cost(normalize_points(pred_points, PC_RANGE),
                                    normalize_points(orders, PC_RANGE),
                                    valid)
    cost = (2 * focal_cost(logits, gt_labels) + 5 * pts).numpy()
    best = min(sum(cost[q, g] for g, q in enumerate(perm))
               for perm in itertools.permutations(range(6), 4))
    got = cost[result.pred_index.numpy(), result.gt_index.numpy()].sum()
    assert np.isclose(got, best)
    assert sorted(result.gt_index.tolist()) == [0, 1, 2, 3]


def test_targets_come_in_the_closest_order():
    line = torch.stack([torch.linspace(-10, 10, 20), torch.zeros(20),
                        torch.zeros(20)], 1)
    corners = torch.tensor([[0, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0]])
    ring = torch.cat([corners, corners[:1]]).float()
    ring = torch.cat([ring[:1].repeat(15, 1), ring])  # 20 points
    gt_points = torch.stack([line, ring])
    gt_labels = torch.tensor([0, 1])
    shifted = ring[[*range(17, 19), *range(0, 17), 17]]
    pred_points = torch.stack([shifted, line.flip(0)])
    logits = torch.zeros(2, 3)
    result = MapHungarianAssigner().assign(logits, pred_points, gt_labels,
                                           gt_points)
    assert result.pred_index.tolist() == [0, 1]
    assert result.gt_index.tolist() == [1, 0]
    torch.testing.assert_close(result.gt_points[1], line.flip(0))
    assert (result.gt_points[0] - shifted).abs().sum() < (
        ring - shifted).abs().sum()


def test_empty_inputs():
    logits, pred_points, gt_labels, gt_points = _scene(0)
    result = MapHungarianAssigner().assign(logits, pred_points,
                                           gt_labels[:0], gt_points[:0])
    assert len(result.pred_index) == 0 and result.num_preds == 6
    assert result.gt_points.shape == (0, 20, 3)


def test_nan_predictions_are_refused_clearly():
    logits, pred_points, gt_labels, gt_points = _scene(1)
    pred_points[2, 5, 0] = float('nan')
    with pytest.raises(ValueError, match='points cost has NaN'):
        MapHungarianAssigner().assign(logits, pred_points, gt_labels,
                                      gt_points)
    logits[0, 0] = float('nan')
    with pytest.raises(ValueError, match='class cost has NaN'):
        MapHungarianAssigner().assign(logits, pred_points, gt_labels,
                                      gt_points)
