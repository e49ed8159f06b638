"""Datasets serving the sample contract (docs/data.md), and the toy
world."""
from .base_map_dataset import BaseMapDataset
from .synthetic_map_dataset import SyntheticMapDataset
from .toy_map_dataset import ToyMapDataset

__all__ = ['BaseMapDataset', 'SyntheticMapDataset', 'ToyMapDataset']
