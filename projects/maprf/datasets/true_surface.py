"""The true ground surface of a scene of a synthetic or Argoverse 2 replay
data root: the height raster its images were rendered on, rebuilt from the
data root's description. Analysis only (bounds and diagnoses of labelers):
rebuilding the world builds its GT, so no labeler calls this."""
import os.path as osp
from typing import Mapping, Sequence

import numpy as np
import torch

from ..geometry import HeightField
from .av2.replay import load_av2_log
from .synthetic.create import GENERATOR
from .synthetic.generator import SPLIT_IDS
from .synthetic.scene import WorldSettings, build_scene

__all__ = ['scene_true_surface']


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
