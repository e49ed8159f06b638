"""MapRF: weakly supervised online HD map construction from 2D labels.

Importing this package registers every MapRF component in the ``maprf``
scope (configs: ``custom_imports=dict(imports=['projects.maprf'])``) and
applies the mmengine fixes of :mod:`projects.maprf.compat` and the atomic
checkpoint writes of :mod:`projects.maprf.engine`.
"""
from . import compat
from .registry import SCOPE

compat.apply_patches()

from . import (datasets, engine, evaluation, geometry,  # noqa: E402
               label_generators, matchers, models, self_training,
               structures, visualization)

engine.make_checkpoint_writes_atomic()

__all__ = [
    'SCOPE', 'compat', 'datasets', 'engine', 'evaluation', 'geometry',
    'label_generators', 'matchers', 'models', 'self_training', 'structures',
    'visualization'
]
