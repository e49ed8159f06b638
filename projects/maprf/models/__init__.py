"""Models: the map model, the MC-NeRF and the toy model."""
from . import map_model, mc_nerf
from .toy_map_model import ToyMapModel

__all__ = ['ToyMapModel', 'map_model', 'mc_nerf']
