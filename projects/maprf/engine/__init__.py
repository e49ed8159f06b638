"""Runner-level pieces of MapRF: atomic checkpoint writes, making a
config's label set on first use, and one round of self-training."""
from .atomic_checkpoints import (make_checkpoint_writes_atomic,
                                 save_checkpoint_atomic)
from .atomic_local_backend import AtomicLocalBackend
from .label_set_preparation import prepare_label_set
from .self_training_round import SelfTrainingRound, file_digest, load_round
from .thread_governor_hook import ThreadGovernorHook

__all__ = [
    'AtomicLocalBackend', 'make_checkpoint_writes_atomic',
    'prepare_label_set', 'save_checkpoint_atomic', 'SelfTrainingRound',
    'file_digest', 'load_round', 'ThreadGovernorHook'
]
