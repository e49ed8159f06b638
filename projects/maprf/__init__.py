"""MapRF: weakly supervised online HD map construction from 2D labels.

Importing this package registers every MapRF component in the ``maprf``
scope (configs: ``custom_imports=dict(imports=['projects.maprf'])``) and
applies the mmengine fixes of :mod:`projects.maprf.compat`.
"""
from . import compat
from .registry import SCOPE

compat.apply_patches()

from . import (datasets, evaluation, geometry,  # noqa: E402
               label_generators, models, structures, visualization)

__all__ = [
    'SCOPE', 'compat', 'datasets', 'evaluation', 'geometry',
    'label_generators', 'models', 'structures', 'visualization'
]
