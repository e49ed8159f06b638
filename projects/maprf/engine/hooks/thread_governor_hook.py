"""ThreadGovernorHook: torch's CPU threads follow the cores other
processes leave free, checked before every iteration (and, through
:func:`runner_governor`, in the self-training rounds' stages)."""
from typing import Optional

from mmengine.hooks import Hook

from ...registry import HOOKS
from ...utils import ThreadGovernor

__all__ = ['ThreadGovernorHook', 'runner_governor']


@HOOKS.register_module()
class ThreadGovernorHook(Hook):
    """Runs a :class:`~projects.maprf.utils.ThreadGovernor` before every
    training, validation and test iteration (it measures once per
    ``interval`` seconds): beside a competing CPU-bound process, torch
    drops to the cores left instead of stalling its threads; alone, it
    keeps all of them.

    Args:
        interval (float): seconds between load measurements.
        max_threads (int, optional): the most threads (default: torch's
            thread count when the hook is built).
    """

    priority = 'VERY_HIGH'

    def __init__(self, interval: float = 1.0,
                 max_threads: Optional[int] = None):
        self.governor = ThreadGovernor(max_threads, interval)

    def before_train_iter(self, runner, batch_idx: int,
                          data_batch: Optional[dict] = None) -> None:
        self.governor.step()

    def before_val_iter(self, runner, batch_idx: int,
                        data_batch: Optional[dict] = None) -> None:
        self.governor.step()

    def before_test_iter(self, runner, batch_idx: int,
                         data_batch: Optional[dict] = None) -> None:
        self.governor.step()


def runner_governor(runner) -> Optional[ThreadGovernor]:
    """The governor of the runner's :class:`ThreadGovernorHook`, for work
    that runs outside its iterations (a self-training round's stages);
    None where the runner has no such hook."""
    return next((hook.governor for hook in runner.hooks
                 if isinstance(hook, ThreadGovernorHook)), None)
