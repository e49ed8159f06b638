import math

import pytest
import torch

from projects.maprf.geometry import (invert_transform, make_transform,
                                     rotation_from_euler,
                                     rotation_from_quaternion,
                                     transform_points)


def random_transforms(num, dtype=torch.float64):
    generator = torch.Generator().manual_seed(0)
    angles = torch.rand(3, num, generator=generator, dtype=dtype) * 6 - 3
    translation = torch.randn(num, 3, generator=generator, dtype=dtype) * 10
    return make_transform(rotation_from_euler(*angles), translation)


def test_make_transform_layout_and_broadcast():
    rotation = torch.eye(3).expand(4, 3, 3)
    transform = make_transform(rotation, torch.tensor([1.0, 2.0, 3.0]))
    assert transform.shape == (4, 4, 4)
    assert torch.equal(transform[:, 3], torch.tensor([0.0, 0, 0, 1]).expand(
        4, 4))
    assert torch.equal(transform[2, :3, 3], torch.tensor([1.0, 2.0, 3.0]))


def test_invert_transform_round_trip():
    transform = random_transforms(5)
    inverse = invert_transform(transform)
    eye = torch.eye(4, dtype=torch.float64).expand(5, 4, 4)
    torch.testing.assert_close(transform @ inverse, eye)
    torch.testing.assert_close(inverse, torch.linalg.inv(transform))


def test_transform_points_round_trip_and_broadcast():
    transform = random_transforms(3)
    points = torch.randn(1, 7, 3, dtype=torch.float64)
    moved = transform_points(transform, points)
    assert moved.shape == (3, 7, 3)
    homogeneous = torch.cat([points, torch.ones(1, 7, 1,
                                                dtype=torch.float64)], -1)
    expected = (homogeneous @ transform.transpose(-1, -2))[..., :3]
    torch.testing.assert_close(moved, expected)
    torch.testing.assert_close(
        transform_points(invert_transform(transform), moved),
        points.expand(3, 7, 3))


def test_euler_axes_and_signs():
    zero, quarter = torch.tensor(0.0), torch.tensor(math.pi / 2)
    x, y, z = torch.eye(3)
    yaw = rotation_from_euler(quarter, zero, zero)
    torch.testing.assert_close(yaw @ x, y)  # yaw 90 degrees: x -> y
    pitch = rotation_from_euler(zero, torch.tensor(0.1), zero)
    nose = pitch @ x
    assert nose[2] < 0  # positive pitch: nose down
    torch.testing.assert_close(nose, torch.tensor(
        [math.cos(0.1), 0.0, -math.sin(0.1)]))
    roll = rotation_from_euler(zero, zero, quarter)
    torch.testing.assert_close(roll @ y, z)  # left side up


def test_euler_is_intrinsic_zyx_product():
    angles = torch.tensor([[0.3, -1.2, 2.0], [0.4, 0.2, -0.5],
                           [-0.7, 1.1, 0.9]], dtype=torch.float64)
    zero, one = torch.zeros(3, dtype=torch.float64), torch.ones(
        3, dtype=torch.float64)
    yaw = rotation_from_euler(angles[0], zero, zero)
    pitch = rotation_from_euler(zero, angles[1], zero)
    roll = rotation_from_euler(zero, zero, angles[2])
    rotation = rotation_from_euler(*angles)
    torch.testing.assert_close(rotation, yaw @ pitch @ roll)
    torch.testing.assert_close(rotation @ rotation.transpose(-1, -2),
                               torch.eye(3, dtype=torch.float64).expand(
                                   3, 3, 3))
    torch.testing.assert_close(torch.linalg.det(rotation), one)


@pytest.mark.parametrize('yaw,pitch,roll', [(math.pi / 2, 0, 0),
                                            (0, 0.3, 0), (0, 0, -0.8),
                                            (0.5, -0.4, 1.3)])
def test_quaternion_matches_euler(yaw, pitch, roll):
    # q = qz(yaw) * qy(pitch) * qx(roll), (w, x, y, z)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    q = torch.tensor([
        cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr
    ], dtype=torch.float64)
    expected = rotation_from_euler(*torch.tensor([yaw, pitch, roll],
                                                 dtype=torch.float64))
    torch.testing.assert_close(rotation_from_quaternion(q), expected)
    # normalised inside: any scale, either sign
    torch.testing.assert_close(rotation_from_quaternion(-3 * q), expected)


def test_quaternion_yaw_90_maps_x_to_y():
    half = math.sqrt(0.5)
    rotation = rotation_from_quaternion(torch.tensor([[half, 0, 0, half]]))
    assert rotation.shape == (1, 3, 3)
    torch.testing.assert_close(rotation[0] @ torch.tensor([1.0, 0, 0]),
                               torch.tensor([0.0, 1, 0]))


def test_dtypes_preserved():
    for dtype in (torch.float32, torch.float64):
        transform = random_transforms(2, dtype)
        points = torch.zeros(2, 4, 3, dtype=dtype)
        assert invert_transform(transform).dtype == dtype
        assert transform_points(transform, points).dtype == dtype
        assert rotation_from_quaternion(torch.ones(4, dtype=dtype)).dtype \
            == dtype
