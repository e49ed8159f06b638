"""Runner-level pieces of MapRF: atomic checkpoint writes, making a
config's label set on first use, and the CPU thread governor's hook
(self-training has its own package, :mod:`projects.maprf.self_training`)."""
from .atomic_checkpoints import (make_checkpoint_writes_atomic,
                                 save_checkpoint_atomic)
from .atomic_local_backend import AtomicLocalBackend
from .hooks import ThreadGovernorHook, runner_governor
from .label_set_preparation import prepare_label_set

__all__ = [
    'AtomicLocalBackend', 'ThreadGovernorHook',
    'make_checkpoint_writes_atomic', 'prepare_label_set', 'runner_governor',
    'save_checkpoint_atomic'
]
