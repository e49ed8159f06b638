"""The MC-NeRF's losses against direct computations."""
import math

import torch

from projects.maprf.models.mc_nerf import (discriminative_loss,
                                           rendered_focal_loss)


def test_focal_loss_on_rendered_probabilities():
    probs = torch.tensor([[0.8, 0.1, 0.0], [0.2, 0.3, 0.0]])
    classes = torch.tensor([0, 255])  # a labelled and a background ray
    loss = rendered_focal_loss(probs, classes, alpha=0.25, gamma=2.0)
    eps = 1e-6

    def term(p, positive):
        p = min(max(p, eps), 1 - eps)
        if positive:
            return -0.25 * (1 - p)**2 * math.log(p)
        return -0.75 * p**2 * math.log(1 - p)

    expected = (term(0.8, True) + term(0.1, False) + term(0.0, False) +
                term(0.2, False) + term(0.3, False) + term(0.0, False))
    assert abs(loss.item() - expected) < 1e-6  # one labelled ray


def test_discriminative_loss_terms():
    # two instances in one image, well separated and compact: only the
    # regulariser is left
    e = torch.tensor([[0.0, 0.0], [0.2, 0.0], [5.0, 0.0], [5.2, 0.0]])
    instances = torch.tensor([1, 1, 2, 2])
    images = torch.zeros(4, dtype=torch.long)
    loss = discriminative_loss(e, instances, images, reg_weight=1.0)
    assert abs(loss.item() - (0.1 + 5.1) / 2) < 1e-4
    # too close: the push term 2 * 1.5 - 1 = 2, squared, both ordered pairs
    near = torch.tensor([[0.0, 0.0], [1.0, 0.0]])
    push = discriminative_loss(near, torch.tensor([1, 2]),
                               torch.zeros(2, dtype=torch.long),
                               reg_weight=0.0)
    assert abs(push.item() - 4.0) < 1e-4
    # the same pair in two images is not pushed; spread within an instance
    # beyond delta_v is pulled: (1 - 0.5)^2 for both rays
    spread = torch.tensor([[0.0, 0.0], [2.0, 0.0]])
    pull = discriminative_loss(spread, torch.tensor([1, 1]),
                               torch.tensor([0, 0]), reg_weight=0.0)
    assert abs(pull.item() - 0.25) < 1e-4
    apart = discriminative_loss(near, torch.tensor([1, 2]),
                                torch.tensor([0, 1]), reg_weight=0.0)
    assert apart.item() < 1e-6
    e.requires_grad_(True)
    discriminative_loss(e, instances, images).backward()
    assert torch.isfinite(e.grad).all()
