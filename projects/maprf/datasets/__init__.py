"""Datasets serving the sample contract (docs/data.md), the toy world,
and a dataset's frames scene by scene (:class:`SceneFrames`, with the one
auxiliary-frame lookup)."""
from .av2_map_dataset import AV2MapDataset
from .base_map_dataset import BaseMapDataset
from .labels2d_noise import Labels2DNoise
from .nuscenes_map_dataset import NuScenesMapDataset
from .scene_frames import SceneFrames, dataset_scenes, frames_at_offsets
from .synthetic_map_dataset import SyntheticMapDataset
from .toy_map_dataset import ToyMapDataset
from .transforms import PackMapInputs

__all__ = [
    'AV2MapDataset', 'BaseMapDataset', 'Labels2DNoise', 'NuScenesMapDataset',
    'PackMapInputs', 'SceneFrames', 'SyntheticMapDataset', 'ToyMapDataset',
    'dataset_scenes', 'frames_at_offsets'
]
