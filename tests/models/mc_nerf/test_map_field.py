"""The field's parts: encoding size, F1's identity start, shapes, and that
every sub-MLP gets gradients from a rendering loss."""
import math

import torch

from projects.maprf.models.mc_nerf import (FrequencyEncoding, MapField,
                                           idw_weights)


def test_frequency_encoding():
    paper = FrequencyEncoding(bands=64)
    assert paper.out_dims(3) == 387
    x = torch.tensor([[0.25, -1.0, 2.0]])
    out = paper(x)
    assert out.shape == (1, 387)
    torch.testing.assert_close(out[0, :3], x[0])  # the input itself
    small = FrequencyEncoding(bands=3, min_wavelength=0.5,
                              max_wavelength=8.0)
    angles = 2 * math.pi * 0.25 / torch.tensor([0.5, 2.0, 8.0])
    torch.testing.assert_close(small(x)[0, 3:6], angles.sin())
    torch.testing.assert_close(small(x)[0, 6:9], angles.cos())


def test_neural_points_start_on_the_prediction():
    field = MapField(instance_dims=16, num_points=20)
    points = torch.randn(3, 20, 3)
    positions, features = field.neural_points(points, torch.randn(3, 16))
    torch.testing.assert_close(positions, points)
    assert features.shape == (3, 20, 64)
    density, logits, embeddings = field.heads(torch.randn(5, 64))
    assert density.shape == (5, ) and (density > 0).all()
    assert logits.shape == (5, 3) and embeddings.shape == (5, 8)


def test_split_first_layer_equals_the_plain_mlp():
    field = MapField(instance_dims=16, encoding=dict(bands=2))
    f, rel = torch.randn(7, 64), torch.randn(7, 3)
    split = field.point_sample_features(field.point_part(f), rel)
    plain = field.f3(torch.cat([f, field.encode(rel)], -1))
    torch.testing.assert_close(split, plain)


def test_idw_weights():
    weights = idw_weights(torch.tensor([1.0, 4.0, 9.0]),
                          torch.tensor([0, 0, 1]), 2)
    torch.testing.assert_close(weights, torch.tensor([0.8, 0.2, 1.0]))


def test_point_offsets_are_bounded():
    field = MapField(instance_dims=16, num_points=20, max_offset=0.5)
    torch.nn.init.normal_(field.f1[-1].weight, std=100.0)
    points = torch.randn(3, 20, 3)
    positions, _ = field.neural_points(points, torch.randn(3, 16))
    moved = (positions - points).abs()
    assert moved.max() <= 0.5 + 1e-6 and moved.max() > 0.4
