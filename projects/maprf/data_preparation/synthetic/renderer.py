"""Renders camera images of a :class:`SceneWorld` by ray casting.

Every pixel's ray (all cameras at once) is intersected with the surface
height field and with the vehicles' boxes; the nearest hit is shaded
(albedo times ambient plus sun light on the surface normal, distance haze),
misses see the sky. Exposure and white balance vary by scene; sensor noise
is drawn from the frame's seed. Vectorized in torch, no loop per pixel.
"""
import numpy as np
import torch
import torch.nn.functional as F

from ...geometry import (HeightField, intersect_rays_boxes,
                         intersect_rays_height_field, pixel_rays)
from ..converters import CameraRig
from .world import SceneWorld

__all__ = ['Renderer']

#: Farthest surface a ray can hit, metres.
MAX_DISTANCE = 150.0


class Renderer:
    """Renders one scene's frames for one rig.

    Args:
        world (SceneWorld): the scene.
        rig (CameraRig): the cameras (image sizes and calibration).
    """

    def __init__(self, world: SceneWorld, rig: CameraRig):
        raster = world.raster
        self.rig = rig
        height = torch.from_numpy(raster.height)
        self.field = HeightField(height, torch.from_numpy(raster.origin),
                                 raster.resolution)
        gy, gx = np.gradient(raster.height, raster.resolution)
        normal = np.stack([-gx, -gy, np.ones_like(gx)], 0)
        normal /= np.linalg.norm(normal, axis=0, keepdims=True)
        self.surface = torch.from_numpy(
            np.concatenate([raster.albedo.transpose(2, 0, 1), normal],
                           0).astype(np.float32))
        self.boxes = torch.from_numpy(world.vehicles.astype(np.float32))
        self.box_colours = torch.from_numpy(
            world.vehicle_colours.astype(np.float32))
        look = world.appearance
        self.gain = torch.tensor(look['gain'], dtype=torch.float32)
        self.sky = (torch.tensor(look['sky_horizon'], dtype=torch.float32),
                    torch.tensor(look['sky_zenith'], dtype=torch.float32))
        self.sun = torch.tensor(look['sun'], dtype=torch.float32)
        origins, directions = [], []
        for k in range(len(rig)):
            o, d = pixel_rays(
                torch.from_numpy(rig.K[k]).float(),
                torch.from_numpy(rig.cam2ego[k]).float(),
                int(rig.sizes[k, 1]), int(rig.sizes[k, 0]))
            origins.append(o.reshape(-1, 3))
            directions.append(d.reshape(-1, 3))
        self.rays_ego = torch.cat(origins), torch.cat(directions)
        self.splits = [int(w * h) for w, h in rig.sizes]

    def _sample_surface(self, xy):
        """Albedo (N, 3) and normals (N, 3) at world XY (N, 2)."""
        out = self.field.sample_layers(self.surface, xy)
        return out[:, :3], F.normalize(out[:, 3:], dim=1)

    def _shade_boxes(self, points, index):
        """Colours (N, 3) of box hits from the face normal."""
        box = self.boxes[index]
        c, s = torch.cos(box[:, 6]), torch.sin(box[:, 6])
        rel = points - box[:, :3]
        local = torch.stack([c * rel[:, 0] + s * rel[:, 1],
                             -s * rel[:, 0] + c * rel[:, 1], rel[:, 2]], 1)
        face = (local / (box[:, 3:6] / 2)).abs().argmax(dim=1)
        normal_local = F.one_hot(face, 3).float() * torch.sign(
            local.gather(1, face[:, None]))
        normal = torch.stack([
            c * normal_local[:, 0] - s * normal_local[:, 1],
            s * normal_local[:, 0] + c * normal_local[:, 1],
            normal_local[:, 2]
        ], 1)
        light = 0.45 + 0.55 * (normal @ self.sun).clamp_min(0)
        return self.box_colours[index] * light[:, None]

    def render(self, ego2global: np.ndarray, seed: int):
        """Images and ray distances of one frame.

        Args:
            ego2global (ndarray): (4, 4) the ego pose, world frame.
            seed (int): seed of the sensor noise.

        Returns:
            tuple: ``images``, a list of C (H, W, 3) uint8 RGB arrays, and
            ``distances``, a list of C (H, W) float32 arrays: metres along
            each pixel's ray to what it sees (inf for the sky).
        """
        pose = torch.from_numpy(ego2global).float()
        o_ego, d_ego = self.rays_ego
        origins = o_ego @ pose[:3, :3].T + pose[:3, 3]
        directions = d_ego @ pose[:3, :3].T
        t, hit = intersect_rays_height_field(origins, directions, self.field,
                                             MAX_DISTANCE, num_steps=64,
                                             num_refine=6)
        t = torch.where(hit, t, torch.full_like(t, float('inf')))
        colour = torch.empty_like(origins)
        box_index = torch.full(t.shape, -1, dtype=torch.long)
        if len(self.boxes):
            t_box, box_index = intersect_rays_boxes(origins, directions,
                                                    self.boxes)
            box_first = t_box < t
            t = torch.where(box_first, t_box, t)
            box_index = torch.where(box_first, box_index,
                                    torch.full_like(box_index, -1))
        ground = torch.isfinite(t) & (box_index < 0)
        points = origins + directions * t.clamp(max=MAX_DISTANCE)[:, None]
        albedo, normal = self._sample_surface(points[ground, :2])
        light = 0.4 + 0.6 * (normal @ self.sun).clamp_min(0)
        colour[ground] = albedo * light[:, None]
        on_box = box_index >= 0
        if on_box.any():
            colour[on_box] = self._shade_boxes(points[on_box],
                                               box_index[on_box])
        horizon, zenith = self.sky
        up = directions[:, 2].clamp(0, 1)[:, None]
        sky_colour = horizon + (zenith - horizon) * up.sqrt()
        sky = ~torch.isfinite(t)
        colour[sky] = sky_colour[sky]
        haze = (1 - torch.exp(-t.clamp(max=1e4) / 250.0))[:, None]
        colour = torch.where(sky[:, None], colour,
                             colour * (1 - haze) + horizon * haze)
        noise = torch.randn(colour.shape,
                            generator=torch.Generator().manual_seed(seed))
        colour = (colour * self.gain + 0.012 * noise).clamp(0, 1)
        pixels = (colour * 255 + 0.5).to(torch.uint8)
        images, distances = [], []
        for k, (p, d) in enumerate(zip(pixels.split(self.splits),
                                       t.split(self.splits))):
            w, h = (int(v) for v in self.rig.sizes[k])
            images.append(p.view(h, w, 3).numpy())
            distances.append(d.view(h, w).numpy())
        return images, distances
