"""Transforms from the sample contract to model inputs."""
from .pack_map_inputs import PackMapInputs

__all__ = ['PackMapInputs']
