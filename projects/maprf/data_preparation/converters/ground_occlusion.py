"""What the ground hides from a camera, for 2D labels drawn from a map: the
distance along every pixel ray to a ground surface (a crest's top, the far
side of a dip), on a coarse grid of each camera, which
:func:`.label_projection.project_labels` takes as its visible-surface
distances. The synthetic renderer gives these distances with its images;
a converter of real logs ray casts them on the log's ground raster.

Cost: one ray per grid pixel, all cameras of a frame cast at once (as the
renderer does); measured in docs/benchmarks.md ("Real data: conversion").
"""
from typing import List, Optional

import numpy as np
import torch

from ...geometry import (HeightField, intersect_rays_height_field,
                         pixel_rays)
from .camera_rig import CameraRig, scale_rig

__all__ = ['occlusion_rig', 'ground_distances']

#: The farthest ground a label can be hidden behind, metres.
MAX_DISTANCE = 150.0


def occlusion_rig(rig: CameraRig, width: int) -> Optional[CameraRig]:
    """The cameras at the grid the ground's distances are cast on.

    Args:
        rig (CameraRig): the cameras (usually at full resolution).
        width (int): pixels along the largest image side of the rig; 0:
            no occlusion by the ground. A rig already smaller is kept.

    Returns:
        CameraRig | None: the scaled rig (same ``cam2ego``), or None for
        ``width`` 0.
    """
    if width < 0:
        raise ValueError(f'the occlusion grid width must be >= 0, got '
                         f'{width}')
    if width == 0:
        return None
    return scale_rig(rig, min(1.0, width / float(rig.sizes.max())))


def ground_distances(field: HeightField, rig: CameraRig,
                     ego2global: np.ndarray) -> List[np.ndarray]:
    """Per camera the distance along each pixel's ray to the ground.

    Args:
        field (HeightField): the ground surface, world (city) frame.
        rig (CameraRig): the cameras at the grid's resolution, with the
            frame's ``cam2ego``.
        ego2global (ndarray): (4, 4) ego to world frame, metres.

    Returns:
        list[ndarray]: per camera (H, W) float32 metres from the camera
        centre (inf: the ray meets no ground within 150 m), (W, H) the
        rig's sizes.
    """
    pose = torch.from_numpy(np.asarray(ego2global, np.float64)).float()
    origins, directions, shapes = [], [], []
    for k in range(len(rig)):  # all cameras' rays cast at once
        w, h = (int(v) for v in rig.sizes[k])
        o, d = pixel_rays(torch.from_numpy(rig.K[k]).float(),
                          torch.from_numpy(rig.cam2ego[k]).float(), h, w)
        origins.append(o.reshape(-1, 3) @ pose[:3, :3].T + pose[:3, 3])
        directions.append(d.reshape(-1, 3) @ pose[:3, :3].T)
        shapes.append((h, w))
    t, hit = intersect_rays_height_field(
        torch.cat(origins), torch.cat(directions), field, MAX_DISTANCE,
        num_steps=64, num_refine=6)
    t = torch.where(hit, t, torch.full_like(t, float('inf'))).numpy()
    parts = np.split(t, np.cumsum([h * w for h, w in shapes])[:-1])
    return [p.reshape(shape) for p, shape in zip(parts, shapes)]
