"""Map model losses against direct formulas; gradients flow; empty matches
give a zero that backpropagates."""
import math

import pytest
import torch

from projects.maprf.models.map_model import (direction_cosine_loss,
                                             points_l1_loss,
                                             sigmoid_focal_loss)


def test_focal_loss_matches_the_definition():
    gen = torch.Generator().manual_seed(0)
    logits = torch.randn(10, 3, generator=gen, dtype=torch.float64)
    labels = torch.tensor([0, 3, 3, 1, 2, 3, 3, 0, 3, 3])  # 3: background
    total = 0.0
    for q in range(10):
        for c in range(3):
            p = 1 / (1 + math.exp(-logits[q, c].item()))
            if labels[q] == c:
                total += -0.25 * (1 - p)**2 * math.log(p)
            else:
                total += -0.75 * p**2 * math.log(1 - p)
    loss = sigmoid_focal_loss(logits, labels)
    assert loss.item() == pytest.approx(total / 4, rel=1e-9)  # 4 foreground


def test_points_l1_is_normalized_and_differentiable():
    pc_range = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    gt = torch.zeros(2, 20, 3)
    pred = gt.clone()
    pred[..., 0] += 6.0  # 0.1 of the x range
    pred.requires_grad_(True)
    loss = points_l1_loss(pred, gt, pc_range)
    assert math.isclose(loss.item(), 0.1, rel_tol=1e-6)
    loss.backward()
    assert pred.grad.abs().sum() > 0


def test_direction_cosine():
    line = torch.stack([torch.arange(5.0), torch.zeros(5)], 1)[None]
    assert direction_cosine_loss(line * 3, line).item() == pytest.approx(0)
    assert direction_cosine_loss(line.flip(1), line).item() == \
        pytest.approx(2)
    across = torch.stack([torch.zeros(5), torch.arange(5.0)], 1)[None]
    assert direction_cosine_loss(across, line).item() == pytest.approx(1)


def test_no_matches_give_a_zero_with_a_graph():
    pred = torch.zeros(0, 20, 3, requires_grad=True)
    for loss in (points_l1_loss(pred, pred.detach(), (-1, -1, -1, 1, 1, 1)),
                 direction_cosine_loss(pred, pred.detach())):
        assert loss.item() == 0 and loss.requires_grad
