"""Pinhole cameras: projection of ego points, rays of pixels, resizing.

Camera frame: OpenCV (x right, y down, z forward). Intrinsics K (3 x 3)
follow the OpenCV pixel-centre convention: pixel (u, v) (column u, row v)
has its centre at continuous coordinates (u, v), u in 0..W-1, v in 0..H-1.
``cam2ego`` (4 x 4) maps camera-frame points to the ego frame (x forward,
y left, z up). Batch dims of K, ``cam2ego`` and the points broadcast (e.g.
K (C, 3, 3), cam2ego (C, 4, 4) and points (C, N, 3) or (1, N, 3)).
"""
from typing import Union

import torch

from .transforms import invert_transform, transform_points

__all__ = ['project_points', 'rays_from_pixels', 'pixel_rays',
           'scale_intrinsics']

#: Smallest depth (metres) divided by in projection.
_MIN_DEPTH = 1e-6


def project_points(points: torch.Tensor, K: torch.Tensor,
                   cam2ego: torch.Tensor):
    """Projects ego-frame points into camera images.

    Args:
        points (Tensor): (..., N, 3) points in the ego frame, metres.
        K (Tensor): (..., 3, 3) intrinsics, pixels.
        cam2ego (Tensor): (..., 4, 4) camera to ego transforms.

    Returns:
        tuple: ``uv`` (..., N, 2) pixel coordinates (u column, v row,
        OpenCV pixel centres), computed with the depth clamped to 1e-6 m, so
        finite but meaningless where ``depth <= 0``; and ``depth`` (..., N)
        the coordinate along the camera's optical (z) axis, metres,
        ``<= 0`` for points behind the camera.
    """
    cam = transform_points(invert_transform(cam2ego), points)
    depth = cam[..., 2]
    normalised = cam[..., :2] / depth.clamp_min(_MIN_DEPTH)[..., None]
    uv = (normalised @ K[..., :2, :2].transpose(-1, -2) +
          K[..., None, :2, 2])
    return uv, depth


def rays_from_pixels(uv: torch.Tensor, K: torch.Tensor,
                     cam2ego: torch.Tensor):
    """Rays through pixel coordinates, in the ego frame.

    Args:
        uv (Tensor): (..., N, 2) pixel coordinates (u column, v row, OpenCV
            pixel centres).
        K (Tensor): (..., 3, 3) intrinsics, pixels.
        cam2ego (Tensor): (..., 4, 4) camera to ego transforms.

    Returns:
        tuple: ``origins`` (..., N, 3), the camera centres in the ego frame,
        metres (an expanded view); and ``directions`` (..., N, 3), unit
        vectors in the ego frame. Every point of a ray in front of the
        camera projects back onto ``uv``.
    """
    homogeneous = torch.cat([uv, torch.ones_like(uv[..., :1])], -1)
    cam_dirs = homogeneous @ torch.linalg.inv(K).transpose(-1, -2)
    dirs = cam_dirs @ cam2ego[..., :3, :3].transpose(-1, -2)
    dirs = dirs / torch.linalg.vector_norm(dirs, dim=-1, keepdim=True)
    origins = cam2ego[..., None, :3, 3].expand(dirs.shape)
    return origins, dirs


def pixel_rays(K: torch.Tensor, cam2ego: torch.Tensor, height: int,
               width: int):
    """Rays through every pixel centre of images, in the ego frame.

    Args:
        K (Tensor): (..., 3, 3) intrinsics of the images, pixels.
        cam2ego (Tensor): (..., 4, 4) camera to ego transforms.
        height (int): image height H, pixels.
        width (int): image width W, pixels.

    Returns:
        tuple: ``origins`` (..., H, W, 3), the camera centres in the ego
        frame, metres (an expanded view); and ``directions`` (..., H, W, 3),
        unit vectors in the ego frame; ``[..., v, u, :]`` is the ray of
        pixel (u, v).
    """
    v, u = torch.meshgrid(
        torch.arange(height, dtype=K.dtype, device=K.device),
        torch.arange(width, dtype=K.dtype, device=K.device),
        indexing='ij')
    uv = torch.stack([u, v], -1).reshape(-1, 2)
    origins, dirs = rays_from_pixels(uv, K, cam2ego)
    shape = dirs.shape[:-2] + (height, width, 3)
    return origins.reshape(shape), dirs.reshape(shape)


def scale_intrinsics(K: torch.Tensor, scale_x: Union[float, torch.Tensor],
                     scale_y: Union[float, torch.Tensor]) -> torch.Tensor:
    """Intrinsics of images resized by (scale_x, scale_y).

    Under the pixel-centre convention a resize maps u to
    ``scale_x * (u + 0.5) - 0.5``: ``fx' = sx fx``, ``skew' = sx skew``,
    ``cx' = sx (cx + 0.5) - 0.5``, likewise for y.

    Args:
        K (Tensor): (..., 3, 3) intrinsics of the original images, pixels.
        scale_x (float | Tensor): new width / old width, a number or (...)
            broadcasting with K's batch dims.
        scale_y (float | Tensor): new height / old height, likewise.

    Returns:
        Tensor: (..., 3, 3) intrinsics of the resized images.
    """
    sx, sy = (torch.as_tensor(s, dtype=K.dtype, device=K.device)[..., None]
              for s in (scale_x, scale_y))
    last = K[..., 2, :]
    row_x = sx * K[..., 0, :] + (sx - 1) / 2 * last
    row_y = sy * K[..., 1, :] + (sy - 1) / 2 * last
    row_x, row_y, last = torch.broadcast_tensors(row_x, row_y, last)
    return torch.stack([row_x, row_y, last], -2)
