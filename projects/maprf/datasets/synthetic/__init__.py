"""The embedded synthetic world: procedural roads on non-planar terrain,
rendered by ray casting, with 2D labels projected from the GT map."""
from .create import check_settings, create_synthetic, synthetic_meta
from .rigs import BUILTIN_RIGS, CameraRig, load_rig, scale_rig
from .scene import WorldSettings, build_scene

__all__ = [
    'check_settings', 'create_synthetic', 'synthetic_meta', 'BUILTIN_RIGS',
    'CameraRig', 'load_rig', 'scale_rig', 'WorldSettings', 'build_scene'
]
