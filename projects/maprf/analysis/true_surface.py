"""The true ground surface of a scene of a synthetic or Argoverse 2 replay
data root: the height raster its images were rendered on, rebuilt from the
data root's description. Analysis only (bounds and diagnoses of labelers):
rebuilding the world builds its GT, so no labeler calls this."""
import os.path as osp
from typing import Mapping, Sequence

import numpy as np
import torch

from ..data_preparation.av2.replay import load_av2_log
from ..data_preparation.synthetic.create import GENERATOR
from ..data_preparation.synthetic.generator import SPLIT_IDS
from ..data_preparation.synthetic.scene import WorldSettings, build_scene
from ..geometry import HeightField, intersect_rays_height_field

__all__ = ['scene_true_surface', 'true_points']


def _height_field(raster) -> HeightField:
    return HeightField(torch.from_numpy(raster.height.astype(np.float64)),
                       torch.from_numpy(np.asarray(raster.origin,
                                                   np.float64)),
                       raster.resolution)


def scene_true_surface(meta: Mapping, split: str, scene: str,
                       logs: Sequence[str] = ()) -> HeightField:
    """The true ground of one scene, world frame.

    Args:
        meta (Mapping): the data root's ``meta.json``.
        split (str): the scene's split ('train', 'val', 'test').
        scene (str): the scene's name.
        logs (Sequence[str]): for a replay data root, the Argoverse 2 log
            folders it was made from (its scene ``av2-<folder name>``).

    Returns:
        HeightField: heights, metres, world frame.

    Raises:
        ValueError: a data root of another kind, a split the synthetic
            world does not know, or a replay scene without its log.
    """
    generator = meta.get('generator')
    settings = WorldSettings(**meta['settings'])
    if generator == GENERATOR:
        if split not in SPLIT_IDS:
            raise ValueError(f'split {split!r}: the synthetic world has '
                             f'{sorted(SPLIT_IDS)}')
        index = int(scene.rsplit('-', 1)[1])
        world, _, _ = build_scene(
            np.random.default_rng([meta['seed'], SPLIT_IDS[split], index]),
            settings)
        return _height_field(world.raster)
    if generator == GENERATOR + '-av2-replay':
        named = {f'av2-{osp.basename(osp.normpath(log))}': log
                 for log in logs}
        if scene not in named:
            raise ValueError(f'{scene}: a replay scene; name its Argoverse '
                             f'2 log folder (got {list(logs)})')
        return _height_field(load_av2_log(named[scene], settings).world.raster)
    raise ValueError(f'a data root made by {generator!r}: its true surface '
                     'is known only for synthetic and replay data roots')


def true_points(origins: np.ndarray, directions: np.ndarray,
                ego2global: np.ndarray, truth: HeightField,
                max_distance: float = 60.0):
    """Where a frame's rays meet the true surface.

    Args:
        origins (ndarray): (M, 3) ray origins, ego frame, metres.
        directions (ndarray): (M, 3) unit directions, ego frame.
        ego2global (ndarray): (4, 4) the frame's pose.
        truth (HeightField): the scene's true ground, world frame
            (:func:`scene_true_surface`).
        max_distance (float): rays meet it within this distance, metres.

    Returns:
        tuple: ``points`` (M, 3) ego frame, metres (along the ray by the
        distance found where it misses) and ``hit`` (M,) bool.
    """
    pose = np.asarray(ego2global, np.float64)
    world_o = origins @ pose[:3, :3].T + pose[:3, 3]
    world_d = directions @ pose[:3, :3].T
    t, hit = intersect_rays_height_field(
        torch.from_numpy(world_o), torch.from_numpy(world_d), truth,
        max_distance, num_steps=128, num_refine=10)
    t, hit = t.numpy(), hit.numpy()
    return origins + directions * t[:, None], hit
