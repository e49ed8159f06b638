"""MapRF's runner hooks: the self-training rounds and the CPU thread
governor."""
from .self_training_hook import SelfTrainingHook
from .thread_governor_hook import ThreadGovernorHook

__all__ = ['SelfTrainingHook', 'ThreadGovernorHook']
