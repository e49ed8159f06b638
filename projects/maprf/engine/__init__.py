"""Runner-level pieces of MapRF: atomic checkpoint writes, making a
config's label set on first use, and self-training (one round, the hook
that runs all rounds, the report)."""
from .atomic_checkpoints import (make_checkpoint_writes_atomic,
                                 save_checkpoint_atomic)
from .atomic_local_backend import AtomicLocalBackend
from .hooks import SelfTrainingHook, ThreadGovernorHook
from .label_set_preparation import prepare_label_set
from .self_training_report import (label_quality, load_report, val_scores,
                                    write_report)
from .self_training_round import (SelfTrainingRound, file_digest,
                                  load_round, with_self_training)

__all__ = [
    'AtomicLocalBackend', 'make_checkpoint_writes_atomic',
    'prepare_label_set', 'save_checkpoint_atomic', 'SelfTrainingRound',
    'file_digest', 'load_round', 'with_self_training', 'SelfTrainingHook', 'ThreadGovernorHook',
    'label_quality', 'load_report', 'val_scores', 'write_report'
]
