"""Models: the map model (being built), the MC-NeRF (later) and the toy
model."""
from . import map_model
from .toy_map_model import ToyMapModel

__all__ = ['ToyMapModel', 'map_model']
