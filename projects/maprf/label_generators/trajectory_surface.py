"""The ground surface of a drive, from its poses alone.

The ego drives on the road, so its poses give the ground along the drive:
under each pose the ground is the pose's own ground plane, which carries
the road's grade (pitch) and cross-slope (roll) there. Each place takes the
height of the ground plane of the nearest pose, so the surface follows
crests, sags and banking along the drive and extends each pose's plane
sideways and beyond the drive's ends.
"""
import numpy as np
import torch
from scipy.spatial import cKDTree

from ..geometry import HeightField

__all__ = ['trajectory_surface']


def trajectory_surface(ego2global: np.ndarray, ground_height: float = 0.0,
                       margin: float = 80.0,
                       resolution: float = 0.5) -> HeightField:
    """A height field of the ground along a drive.

    Args:
        ego2global (ndarray): (T, 4, 4) the ego poses of the drive, world
            frame, metres.
        ground_height (float): the ground's z in the ego frame, metres.
        margin (float): extent of the field around the drive, metres.
        resolution (float): cell size, metres.

    Returns:
        HeightField: world frame, float64.
    """
    poses = np.asarray(ego2global, np.float64)
    up = poses[:, :3, 2]
    ground = poses[:, :3, 3] + up * ground_height
    lo = ground[:, :2].min(0) - margin
    hi = ground[:, :2].max(0) + margin
    cols = int(np.ceil((hi[0] - lo[0]) / resolution)) + 1
    rows = int(np.ceil((hi[1] - lo[1]) / resolution)) + 1
    x, y = np.meshgrid(lo[0] + np.arange(cols) * resolution,
                       lo[1] + np.arange(rows) * resolution)
    cells = np.stack([x.ravel(), y.ravel()], 1)
    _, nearest = cKDTree(ground[:, :2]).query(cells)
    offset = cells - ground[nearest, :2]
    normal = up[nearest]
    z = ground[nearest, 2] - (normal[:, 0] * offset[:, 0] +
                              normal[:, 1] * offset[:, 1]) / normal[:, 2]
    return HeightField(torch.from_numpy(z.reshape(rows, cols)),
                       torch.from_numpy(lo), resolution)
