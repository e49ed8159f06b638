"""The scatter-and-gather decoder: refinement in logit space, detached
between layers."""
import torch
from torch import nn

from projects.maprf.models.map_model import (InstancePointAttention,
                                             InstancePointDecoder,
                                             inverse_sigmoid)


def _decoder(layers=2):
    return InstancePointDecoder(embed_dims=16, num_layers=layers,
                                num_heads=4, num_points=5, num_samples=2,
                                ffn_dims=32, dropout=0.0)


def _inputs():
    gen = torch.Generator().manual_seed(0)
    return (torch.randn(2, 3, 16, generator=gen),
            torch.randn(2, 3, 16, generator=gen),
            torch.rand(2, 3, 5, 3, generator=gen),
            torch.randn(2, 16, 6, 8, generator=gen))


def test_zero_updates_keep_the_reference_points():
    query, pos, reference, bev = _inputs()
    zero = nn.Linear(16, 15)
    nn.init.zeros_(zero.weight)
    nn.init.zeros_(zero.bias)
    states, points = _decoder()(query, pos, reference, bev, [zero, zero])
    assert len(states) == len(points) == 2
    assert states[0].shape == (2, 3, 16)
    for refined in points:
        assert torch.allclose(refined, reference, atol=1e-5)


def test_updates_add_in_logit_space_and_are_detached_between_layers():
    query, pos, reference, bev = _inputs()
    regs = nn.ModuleList(nn.Linear(16, 15) for _ in range(2))
    states, points = _decoder()(query, pos, reference, bev, regs)
    expected = (regs[0](states[0]).view(reference.shape) +
                inverse_sigmoid(reference)).sigmoid()
    assert torch.allclose(points[0], expected, atol=1e-6)
    points[1].sum().backward()
    # the last layer's points reach the first regression branch only
    # through the queries, not through the (detached) reference points
    assert regs[0].weight.grad is None
    assert regs[1].weight.grad.abs().sum() > 0


def test_gather_sees_every_point():
    attention = InstancePointAttention(embed_dims=8, num_points=4,
                                       num_heads=2, num_samples=2,
                                       dropout=0.0)
    query = torch.randn(1, 2, 8)
    reference = torch.rand(1, 2, 4, 3, requires_grad=True)
    out = attention(query, reference, torch.randn(1, 8, 5, 5))
    assert out.shape == (1, 2, 8)
    out[0, 0].sum().backward()
    # every point of instance 0 moves its output; instance 1 does not
    assert (reference.grad[0, 0, :, :2].abs().sum(-1) > 0).all()
    assert reference.grad[0, 1].abs().sum() == 0
