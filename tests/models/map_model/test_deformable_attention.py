"""Deformable attention in pure PyTorch: samples land where the
normalized locations say, weights combine them."""
import torch

from projects.maprf.models.map_model import (DeformableAttention,
                                             deformable_sample,
                                             sine_embedding)


def _ramp(height, width):
    """(1, 1, 2, H, W): channel 0 is the column, channel 1 the row."""
    rows, cols = torch.meshgrid(torch.arange(height).float(),
                                torch.arange(width).float(), indexing='ij')
    return torch.stack([cols, rows])[None, None]


def test_samples_are_bilinear_at_pixel_centre_coordinates():
    value = _ramp(6, 10)
    # x = 0.35 of the width: column 0.35 * 10 - 0.5 = 3.0; y = 0.5: row 2.5
    locations = torch.tensor([0.35, 0.5]).view(1, 1, 1, 1, 2)
    out = deformable_sample(value, locations, torch.ones(1, 1, 1, 1))
    assert torch.allclose(out[0, 0], torch.tensor([3.0, 2.5]))


def test_weights_combine_the_samples():
    value = _ramp(6, 10)
    locations = torch.tensor([[0.25, 0.25], [0.75, 0.75]]).view(1, 1, 1, 2,
                                                                  2)
    weights = torch.tensor([0.25, 0.75]).view(1, 1, 1, 2)
    out = deformable_sample(value, locations, weights)
    first = torch.tensor([0.25 * 10 - 0.5, 0.25 * 6 - 0.5])
    second = torch.tensor([0.75 * 10 - 0.5, 0.75 * 6 - 0.5])
    assert torch.allclose(out[0, 0], 0.25 * first + 0.75 * second)


def test_samples_outside_the_map_are_zero():
    value = _ramp(6, 10) + 1
    locations = torch.tensor([1.5, 0.5]).view(1, 1, 1, 1, 2)
    out = deformable_sample(value, locations, torch.ones(1, 1, 1, 1))
    assert torch.count_nonzero(out) == 0


def test_the_module_runs_and_has_gradients():
    attention = DeformableAttention(embed_dims=16, num_heads=4,
                                    num_points=3, dropout=0.0)
    query = torch.randn(2, 7, 16, requires_grad=True)
    out = attention(query, torch.rand(2, 7, 2), torch.randn(2, 16, 5, 9))
    assert out.shape == (2, 7, 16)
    out.sum().backward()
    assert query.grad is not None and torch.isfinite(query.grad).all()


def test_sine_embedding():
    coords = torch.tensor([[0.0, 0.25]])
    out = sine_embedding(coords, num_feats=8)
    assert out.shape == (1, 16)
    # x = 0: sines 0, cosines 1
    assert torch.allclose(out[0, :4], torch.zeros(4))
    assert torch.allclose(out[0, 4:8], torch.ones(4))
    # y = 0.25, the first band: sin(pi / 2) = 1
    assert torch.isclose(out[0, 8], torch.tensor(1.0))
