"""MapRF's runner hooks: the CPU thread governor (the self-training hook is
in :mod:`projects.maprf.self_training`)."""
from .thread_governor_hook import ThreadGovernorHook, runner_governor

__all__ = ['ThreadGovernorHook', 'runner_governor']
