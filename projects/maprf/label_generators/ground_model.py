"""GroundModel: where a frame's rays meet its ground, raised by given
elevations (the ground model of IPM)."""
from typing import Optional

import numpy as np
import torch

from ..geometry import (HeightField, intersect_rays_height_field,
                        intersect_rays_plane)

__all__ = ['GroundModel']


class GroundModel:
    """A frame's ground: the plane ``z = base_height`` of its ego frame, or
    a height field (world frame) when one is given (e.g. the drive's
    ground from the poses, :func:`.trajectory_surface`).

    Args:
        ego2global (ndarray): (4, 4) the frame's pose.
        base_height (float): the ground plane's z, ego frame, metres.
        field (HeightField, optional): the ground, world frame.
        max_distance (float): farther intersections are misses, metres.
    """

    def __init__(self, ego2global: np.ndarray, base_height: float,
                 field: Optional[HeightField] = None,
                 max_distance: float = 60.0):
        self.pose = np.asarray(ego2global, np.float64)
        self.base = float(base_height)
        self.field = field
        self.max_distance = float(max_distance)

    def cast(self, origins: np.ndarray, directions: np.ndarray,
             elevations: np.ndarray):
        """Where rays meet the ground raised by elevations.

        Args:
            origins (ndarray): (R, 3) ray origins, ego frame, metres.
            directions (ndarray): (R, 3) unit directions, ego frame.
            elevations (ndarray): (C, R) or (C, 1) or (C,) the ground's
                rise for each candidate (row) and ray, metres; (C,)
                raises all rays alike.

        Returns:
            tuple: ``points`` (C, R, 3), ego frame, metres (the origins
            where there is no hit), and ``hit`` (C, R) bool: the ray meets
            the raised ground within ``max_distance``.
        """
        origins = np.asarray(origins, np.float64)
        directions = np.asarray(directions, np.float64)
        lift = np.asarray(elevations, np.float64)
        if lift.ndim == 1:
            lift = lift[:, None]
        lift = np.broadcast_to(lift, (len(lift), len(origins)))
        num = len(lift)
        if self.field is None:
            t, hit = intersect_rays_plane(
                torch.from_numpy(origins)[None].expand(num, -1, -1),
                torch.from_numpy(directions)[None].expand(num, -1, -1),
                torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64),
                torch.from_numpy(self.base + lift))
            t, hit = t.numpy(), hit.numpy()
        else:  # lower the rays instead of raising the surface
            rotation, shift = self.pose[:3, :3], self.pose[:3, 3]
            world_o = (origins @ rotation.T + shift)[None].repeat(num, 0)
            world_o[..., 2] -= lift
            world_d = (directions @ rotation.T)[None].repeat(num, 0)
            t, hit = intersect_rays_height_field(
                torch.from_numpy(world_o.reshape(-1, 3)),
                torch.from_numpy(world_d.reshape(-1, 3)), self.field,
                self.max_distance, num_steps=64, num_refine=8)
            t = t.numpy().reshape(num, -1)
            hit = hit.numpy().reshape(num, -1)
        hit = hit & (t <= self.max_distance)
        t = np.where(hit, t, 0.0)
        return origins[None] + directions[None] * t[..., None], hit
