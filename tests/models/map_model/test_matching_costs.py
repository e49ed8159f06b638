"""Matching costs against direct formulas."""
import numpy as np
import torch

from projects.maprf.models.map_model import (focal_cost, normalize_points,
                                             ordered_points_l1_cost)
from projects.maprf.structures import permute_points


def test_focal_cost_matches_the_formula():
    logits = torch.tensor([[2.0, -1.0, 0.0], [-3.0, 0.5, 1.0]])
    labels = torch.tensor([2, 0, 0])
    cost = focal_cost(logits, labels)
    p = torch.sigmoid(logits).double().numpy()
    for q in range(2):
        for g, c in enumerate(labels.tolist()):
            pos = -np.log(p[q, c]) * 0.25 * (1 - p[q, c])**2
            neg = -np.log(1 - p[q, c]) * 0.75 * p[q, c]**2
            assert np.isclose(cost[q, g].item(), pos - neg, atol=1e-6)
    assert cost[0, 0] < cost[1, 1]  # the confident query costs less


def test_normalize_points_per_axis():
    pc_range = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    points = torch.tensor([[-30.0, 15.0, -1.0], [0.0, 0.0, 3.0]])
    np.testing.assert_allclose(normalize_points(points, pc_range).numpy(),
                               [[0, 1, 0.5], [0.5, 0.5, 1]])
    np.testing.assert_allclose(
        normalize_points(points[:, :2], pc_range).numpy(), [[0, 1],
                                                            [0.5, 0.5]])


def test_points_cost_takes_the_cheapest_equivalent_order():
    line = torch.stack([torch.linspace(0, 1, 5), torch.zeros(5)], 1)
    ring = torch.tensor([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0.0]])
    gt = torch.stack([line, ring])
    orders, valid = permute_points(gt, torch.tensor([False, True]))
    preds = torch.stack([line.flip(0), ring[[2, 3, 0, 1, 2]]])
    cost, order = ordered_points_l1_cost(preds, orders, valid)
    assert cost[0, 0] == 0 and order[0, 0] == 1  # the reversed order
    assert cost[1, 1] == 0 and order[1, 1] == 2  # shifted by two
    brute = [[min(float((preds[q] - orders[g, s]).abs().sum())
                  for s in range(orders.shape[1]) if valid[g, s])
              for g in range(2)] for q in range(2)]
    np.testing.assert_allclose(cost.numpy(), brute, rtol=1e-6)
