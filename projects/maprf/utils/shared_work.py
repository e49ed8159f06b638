"""Work that the processes of one run share without a barrier: which
process this is, and waiting for files that others write.

Long work done by some processes (generating a dataset, making a label
set) is split by scene among all processes; each writes its part
atomically, and whoever needs the whole polls for it. No process waits at
a collective for work of unbounded length, so no process-group timeout can
expire, and the same code runs before the process group exists (under
``torchrun`` or Slurm, every process starts the tool at once).
"""
import os
import time
from typing import Callable, Tuple

from mmengine.dist import get_dist_info, is_distributed
from mmengine.logging import print_log

__all__ = ['process_rank', 'wait_until']


def process_rank() -> Tuple[int, int]:
    """This process's rank and the number of processes of the run: from
    the process group if there is one, else from the launcher's
    environment (``RANK`` / ``WORLD_SIZE`` of torchrun, ``SLURM_PROCID`` /
    ``SLURM_NTASKS`` of Slurm), else (0, 1).
    """
    if is_distributed():
        return get_dist_info()
    for rank, world in (('RANK', 'WORLD_SIZE'),
                        ('SLURM_PROCID', 'SLURM_NTASKS')):
        if rank in os.environ and world in os.environ:
            return int(os.environ[rank]), int(os.environ[world])
    return 0, 1


def wait_until(ready: Callable[[], bool], what: str,
               poll_seconds: float = 2.0, report_seconds: float = 60.0
               ) -> None:
    """Polls until ``ready()`` is true, logging every ``report_seconds``.

    Args:
        ready (callable): returns whether the awaited work is there.
        what (str): what is awaited, for the log.
        poll_seconds (float): seconds between looks.
        report_seconds (float): seconds between log lines.
    """
    start = last = time.monotonic()
    while not ready():
        now = time.monotonic()
        if now - last >= report_seconds:
            print_log(f'waiting for {what} ({now - start:.0f} s)',
                      logger='current')
            last = now
        time.sleep(poll_seconds)
