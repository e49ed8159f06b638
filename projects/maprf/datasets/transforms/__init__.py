"""Transforms from the sample contract to model inputs."""
from .pack_map_inputs import PackMapInputs, resize_semantic

__all__ = ['PackMapInputs', 'resize_semantic']
