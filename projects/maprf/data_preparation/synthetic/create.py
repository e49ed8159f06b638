"""Creates a synthetic dataset: both splits, resumably (see
:mod:`.generator` for the files)."""
from dataclasses import asdict
from typing import Dict

import numpy as np

from ...utils import check_path_name
from ..converters import check_settings, load_rig
from .generator import SPLIT_IDS, generate_split
from .scene import WorldSettings, build_scene

__all__ = ['GENERATOR', 'create_synthetic', 'synthetic_meta']

GENERATOR = 'maprf-synthetic-2'


def synthetic_meta(settings: WorldSettings, scenes: Dict[str, int],
                   seed: int) -> dict:
    """What a synthetic data root records about how it was made (and
    ``ego_height``: the ego origin is on the ground, 0 m above it). The
    road features switched off are recorded only when there are some, so
    roots made before the switches existed stay valid."""
    recorded = asdict(settings)
    if not recorded['features']:
        del recorded['features']
    return dict(generator=GENERATOR, source='MapRF synthetic world',
                settings=recorded, seed=seed, scenes=dict(scenes),
                ego_height=0.0)


def create_synthetic(root: str, settings: WorldSettings,
                     scenes: Dict[str, int], seed: int = 0,
                     progress: bool = True, rank: int = 0,
                     world_size: int = 1, workers: int = 1) -> None:
    """Generates (or finishes) a synthetic dataset, shared by the
    processes of a run without a barrier (see :func:`.generate_split`).

    Args:
        root (str): the data root.
        settings (WorldSettings): the world's settings.
        scenes (dict[str, int]): scenes per split, e.g. ``{'train': 40,
            'val': 8}``; splits draw from disjoint seeds.
        seed (int): the dataset's seed.
        progress (bool): show progress bars.
        rank (int): this process's rank.
        world_size (int): the processes sharing the work.
        workers (int): processes of a single process's generation
            (forked, :func:`run_shares`).

    Raises:
        ValueError: a split name that cannot be a file name or that the
            world does not know (it draws its seeds from ``SPLIT_IDS``),
            before anything is written.
    """
    for split in scenes:
        check_path_name(split, 'split name')
        if split not in SPLIT_IDS:
            raise ValueError(f'split {split!r}: the synthetic world has the '
                             f'splits {sorted(SPLIT_IDS)}')
    meta = synthetic_meta(settings, scenes, seed)
    check_settings(root, meta)
    rig = load_rig(settings.rig, settings.image_scale)
    for split, count in scenes.items():
        names = [f'syn-{split}-{i:04d}' for i in range(count)]

        def make_scene(i, split=split):
            scene_seed = [seed, SPLIT_IDS[split], i]
            world, poses, stamps = build_scene(
                np.random.default_rng(scene_seed), settings)
            return world, poses, stamps, int(
                np.random.default_rng(scene_seed).integers(2**31)), rig

        generate_split(root, split, names, make_scene, settings,
                       dict(meta, rig=rig.to_dict()), progress, rank,
                       world_size, workers=workers)
