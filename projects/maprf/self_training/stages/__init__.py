"""The stages of a self-training round: map-model predictions with
instance features, matching, the MC-NeRF's training rays and training,
and the stage folder that makes a round resumable."""
from .map_predictions import predict_split, predict_with_features
from .matching import dump_matches, load_matches, match_split
from .nerf_training import (load_nerf, ray_batch, save_nerf, train_nerf,
                            training_step)
from .stage_folder import StageFolder
from .training_rays import (background_rays, dump_ray_pools,
                            frame_training_rays,
                            load_ray_pools, make_ray_pools)

__all__ = [
    'StageFolder', 'background_rays', 'dump_matches', 'dump_ray_pools',
    'frame_training_rays', 'load_matches', 'load_nerf',
    'load_ray_pools', 'make_ray_pools', 'match_split', 'predict_split',
    'predict_with_features', 'ray_batch', 'save_nerf', 'train_nerf',
    'training_step'
]
