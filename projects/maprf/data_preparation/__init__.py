"""Data preparation, apart from training: the embedded synthetic world,
the Argoverse 2 replay, the Argoverse 2 and nuScenes converters, the kit
they share, and making a config's data roots on first use. Every writer
here reads or makes the 3D GT; no training path imports this package
(``tests/test_import_layers.py``)."""
from .data_root_preparation import prepare_data_roots, prepare_synthetic

__all__ = ['prepare_data_roots', 'prepare_synthetic']
