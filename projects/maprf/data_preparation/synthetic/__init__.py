"""The embedded synthetic world: procedural roads on non-planar terrain,
rendered by ray casting, with 2D labels projected from the GT map (camera
rigs, projection and the data-root layout are the converters' kit,
:mod:`..converters`)."""
from .create import create_synthetic, synthetic_meta
from .scene import WorldSettings, build_scene

__all__ = ['create_synthetic', 'synthetic_meta', 'WorldSettings',
           'build_scene']
