"""Datasets serving the sample contract (see ``docs``), and the toy world."""
from .toy_map_dataset import ToyMapDataset

__all__ = ['ToyMapDataset']
