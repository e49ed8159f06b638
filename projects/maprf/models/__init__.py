"""Models: the map model (later), the MC-NeRF (later) and the toy model."""
from .toy_map_model import ToyMapModel

__all__ = ['ToyMapModel']
