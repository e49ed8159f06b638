"""Creates a synthetic dataset: both splits, resumably (see
:mod:`.generator` for the files)."""
import json
import os.path as osp
from dataclasses import asdict
from typing import Dict

import numpy as np

from .generator import SPLIT_IDS, generate_split
from .rigs import load_rig
from .scene import WorldSettings, build_scene

__all__ = ['create_synthetic', 'synthetic_meta', 'check_settings']

GENERATOR = 'maprf-synthetic-1'


def check_settings(root: str, meta: dict) -> None:
    """Raises if ``root`` was made with other settings than ``meta``."""
    path = osp.join(root, 'meta.json')
    if not osp.exists(path):
        return
    try:
        with open(path, encoding='utf-8') as f:
            existing = json.load(f)
    except json.JSONDecodeError as e:
        raise ValueError(f'{path}: not valid JSON ({e}); a truncated file? '
                         'Delete the data root to start over') from None
    meta = json.loads(json.dumps(meta))  # tuples as JSON stores them
    keys = [k for k in ('generator', 'version', 'settings', 'seed', 'scenes',
                        'logs')
            if k in meta]
    if any(existing.get(k) != meta.get(k) for k in keys):
        raise ValueError(
            f'{path}: the data root was made with other world settings '
            f'({ {k: existing.get(k) for k in keys} }) than asked '
            f'({ {k: meta.get(k) for k in keys} }); delete the folder or '
            'point data_root elsewhere')


def synthetic_meta(settings: WorldSettings, scenes: Dict[str, int],
                   seed: int) -> dict:
    """What a synthetic data root records about how it was made."""
    return dict(generator=GENERATOR, source='MapRF synthetic world',
                settings=asdict(settings), seed=seed, scenes=dict(scenes))


def create_synthetic(root: str, settings: WorldSettings,
                     scenes: Dict[str, int], seed: int = 0,
                     progress: bool = True) -> None:
    """Generates (or finishes) a synthetic dataset.

    Args:
        root (str): the data root.
        settings (WorldSettings): the world's settings.
        scenes (dict[str, int]): scenes per split, e.g. ``{'train': 40,
            'val': 8}``; splits draw from disjoint seeds.
        seed (int): the dataset's seed.
        progress (bool): show progress bars.
    """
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
                       dict(meta, rig=rig.to_dict()), progress)
