"""Rigid transforms (SE(3)) as 4 x 4 matrices, and rotations.

A transform ``T`` (..., 4, 4) maps points of a source frame to a target
frame: ``p_target = R @ p_source + t`` with ``R = T[..., :3, :3]`` and
``t = T[..., :3, 3]`` (``cam2ego`` maps camera points to the ego frame).
"""
import torch

__all__ = ['make_transform', 'invert_transform', 'transform_points',
           'rotation_from_euler', 'rotation_from_quaternion']


def make_transform(rotation: torch.Tensor,
                   translation: torch.Tensor) -> torch.Tensor:
    """The 4 x 4 transform of a rotation and a translation.

    Args:
        rotation (Tensor): (..., 3, 3) rotation matrices, source to target
            frame.
        translation (Tensor): (..., 3) the source frame's origin in the
            target frame, metres; batch dims broadcast with ``rotation``'s.

    Returns:
        Tensor: (..., 4, 4) transforms, last row (0, 0, 0, 1).
    """
    batch = torch.broadcast_shapes(rotation.shape[:-2],
                                   translation.shape[:-1])
    out = rotation.new_zeros(batch + (4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = translation
    out[..., 3, 3] = 1
    return out


def invert_transform(transform: torch.Tensor) -> torch.Tensor:
    """The inverse of rigid transforms: (R^T, -R^T t).

    Args:
        transform (Tensor): (..., 4, 4) rigid transforms (orthonormal
            rotation part), source to target frame.

    Returns:
        Tensor: (..., 4, 4) transforms, target to source frame.
    """
    rotation_t = transform[..., :3, :3].transpose(-1, -2)
    translation = transform[..., :3, 3:]
    return make_transform(rotation_t, -(rotation_t @ translation)[..., 0])


def transform_points(transform: torch.Tensor,
                     points: torch.Tensor) -> torch.Tensor:
    """Applies transforms to points.

    Args:
        transform (Tensor): (..., 4, 4) transforms, source to target frame;
            batch dims broadcast with those of ``points``.
        points (Tensor): (..., N, 3) points in the source frame, metres.

    Returns:
        Tensor: (..., N, 3) the points in the target frame, metres.
    """
    rotation = transform[..., :3, :3]
    translation = transform[..., None, :3, 3]
    return points @ rotation.transpose(-1, -2) + translation


def rotation_from_euler(yaw: torch.Tensor, pitch: torch.Tensor,
                        roll: torch.Tensor) -> torch.Tensor:
    """Rotation matrices of intrinsic z-y'-x'' Euler angles.

    ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``, each the standard right-handed
    rotation about its axis by its angle (counter-clockwise seen from the
    positive axis). In the ego frame (x forward, y left, z up): positive
    yaw turns x towards +y (to the left); positive pitch turns x towards -z,
    i.e. nose down, since ``Ry(pitch) @ (1, 0, 0) = (cos pitch, 0,
    -sin pitch)``; positive roll turns y towards +z (left side up).

    Args:
        yaw (Tensor): (...) rotation about z, radians.
        pitch (Tensor): (...) rotation about the rotated y axis, radians.
        roll (Tensor): (...) rotation about the twice rotated x axis,
            radians; the three broadcast together.

    Returns:
        Tensor: (..., 3, 3) rotation matrices.
    """
    yaw, pitch, roll = torch.broadcast_tensors(yaw, pitch, roll)
    cy, sy = torch.cos(yaw), torch.sin(yaw)
    cp, sp = torch.cos(pitch), torch.sin(pitch)
    cr, sr = torch.cos(roll), torch.sin(roll)
    rows = [
        cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
        -sp, cp * sr, cp * cr
    ]
    return torch.stack(rows, -1).reshape(yaw.shape + (3, 3))


def rotation_from_quaternion(q: torch.Tensor) -> torch.Tensor:
    """Rotation matrices of quaternions in (w, x, y, z) order.

    The order of Argoverse 2 and nuScenes (pyquaternion). Quaternions are
    normalised first, so any non-zero scale gives the same rotation.

    Args:
        q (Tensor): (..., 4) quaternions (w, x, y, z), non-zero.

    Returns:
        Tensor: (..., 3, 3) rotation matrices.
    """
    unit = q / torch.linalg.vector_norm(q, dim=-1, keepdim=True)
    w, x, y, z = unit.unbind(-1)
    rows = [
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    ]
    return torch.stack(rows, -1).reshape(q.shape[:-1] + (3, 3))
