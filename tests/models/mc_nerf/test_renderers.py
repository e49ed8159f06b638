"""Volume rendering against the direct formula, ray by ray."""
import math

import torch

from projects.maprf.models.mc_nerf import (ray_argmax_depth, render_values,
                                           render_weights)


def test_weights_match_the_direct_formula():
    density = torch.tensor([0.5, 2.0, 0.0, 1.0, 3.0, 0.2],
                           requires_grad=True)
    rays = torch.tensor([0, 0, 0, 2, 2, 3])
    weights, opacity = render_weights(density, rays, 4, 0.3)
    expected = []
    for ray in range(4):
        seen = 0.0
        for d in density[rays == ray].tolist():
            expected.append(math.exp(-seen) * (1 - math.exp(-d * 0.3)))
            seen += d * 0.3
    torch.testing.assert_close(weights, torch.tensor(expected))
    torch.testing.assert_close(opacity[1], torch.tensor(0.0))  # no samples
    torch.testing.assert_close(opacity[0], weights[:3].sum())
    values = torch.arange(12.0).view(6, 2)
    rendered = render_values(weights, values, rays, 4)
    torch.testing.assert_close(rendered[2], (weights[3:5, None] *
                                             values[3:5]).sum(0))
    rendered.sum().backward()
    assert torch.isfinite(density.grad).all() and density.grad.abs().sum() > 0


def test_argmax_depth_per_ray():
    values = torch.tensor([0.5, 2.0, 2.0, 1.0, 3.0])
    depths = torch.tensor([1.0, 1.3, 1.6, 4.0, 4.3])
    rays = torch.tensor([0, 0, 0, 2, 2])
    maximum, depth = ray_argmax_depth(values, depths, rays, 3)
    torch.testing.assert_close(maximum, torch.tensor([2.0, 0.0, 3.0]))
    torch.testing.assert_close(depth, torch.tensor([1.3, 0.0, 4.3]))
