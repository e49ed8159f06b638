"""Torch's CPU thread count fitted to the cores other processes leave free.

torch splits each parallel operation evenly over its threads (OpenMP,
static schedule) and waits for the last one; the waiting threads spin.
When another process takes a core, one of torch's threads shares it and
every operation waits for that thread's slices, while the spinning ones
burn the cycles it needs: one competing process on 2 cores made a training
iteration up to 3 times slower with 2 threads, against 1.1 times with 1
(docs/benchmarks.md, "Training speed"). :class:`ThreadGovernor` measures,
every ``interval`` seconds, how many cores other processes used (Linux
``/proc/stat``, the cores this process may run on, less this process's own
CPU time) and sets ``torch.set_num_threads`` to the cores left, between 1
and the thread count torch started with.

Work outside the runner's iterations steps a governor in its loops
(:func:`governed`): a self-training round's prediction, field training and
labelling, and the labelling of a split (``write_label_set``).

The cores this process may run on are those of any of its threads: with
``OMP_PROC_BIND`` OpenMP binds every thread of torch to one core, the
main thread included, and the main thread's core alone would make a
process that ran one single-threaded second (an evaluation) look like a
1-core process for the rest of its run.
"""
import os
import time
from typing import Iterable, Iterator, Optional, Sequence

import torch

__all__ = ['ThreadGovernor', 'governed', 'process_cpus', 'threads_for_load']

_STAT = '/proc/stat'
_TASKS = '/proc/self/task'
# /proc/stat columns: user nice system idle iowait irq softirq steal ...
_IDLE_COLUMNS = (3, 4)


def threads_for_load(others: float, cores: int, max_threads: int) -> int:
    """The thread count for the cores other processes leave.

    Args:
        others (float): cores other processes used, on average (e.g. 1.0:
            one CPU-bound process).
        cores (int): cores this process may run on.
        max_threads (int): the most threads to use.

    Returns:
        int: ``round(cores - others)``, between 1 and ``max_threads``.
    """
    return max(1, min(max_threads, int(cores - others + 0.5)))


def busy_seconds(cpus: Sequence[int], stat: str = _STAT) -> Optional[float]:
    """CPU seconds the given cores have spent busy since boot (every
    column of ``/proc/stat`` but idle and iowait; steal counts as busy).

    Args:
        cpus (Sequence[int]): core ids.
        stat (str): the statistics file.

    Returns:
        float, or None where the file is missing (not Linux).
    """
    try:
        with open(stat, encoding='ascii') as f:
            lines = f.readlines()
    except OSError:
        return None
    wanted = {f'cpu{i}' for i in cpus}
    ticks = 0
    for line in lines:
        fields = line.split()
        if fields and fields[0] in wanted:
            values = [int(v) for v in fields[1:]]
            ticks += sum(values) - sum(values[i] for i in _IDLE_COLUMNS)
    return ticks / os.sysconf('SC_CLK_TCK')


def process_cpus(tasks: str = _TASKS) -> set:
    """The cores any thread of this process may run on (the union of the
    threads' affinity masks; the calling thread's mask where ``tasks``
    cannot be read).

    Args:
        tasks (str): the folder of this process's thread ids.

    Returns:
        set: core ids.
    """
    cpus = set(os.sched_getaffinity(0))
    try:
        tids = os.listdir(tasks)
    except OSError:
        return cpus
    for tid in tids:
        try:
            cpus |= os.sched_getaffinity(int(tid))
        except OSError:  # the thread ended since the listing
            continue
    return cpus


def _own_seconds() -> float:
    """CPU seconds of this process (all its threads)."""
    times = os.times()
    return times.user + times.system


class ThreadGovernor:
    """Sets torch's thread count to the cores other processes leave free.

    Call :meth:`step` often from the thread that runs torch (e.g. before
    each training iteration); it measures and decides once ``interval``
    seconds have passed since the last measurement, and costs a clock read
    otherwise.

    Args:
        max_threads (int, optional): the most threads (default: torch's
            thread count now, i.e. ``OMP_NUM_THREADS`` or the cores).
        interval (float): seconds between measurements.
        stat (str): the kernel's CPU statistics file.
    """

    def __init__(self, max_threads: Optional[int] = None,
                 interval: float = 1.0, stat: str = _STAT):
        self.max_threads = max_threads or torch.get_num_threads()
        self.interval = interval
        self.stat = stat
        self.cpus = sorted(process_cpus())
        self._last = None

    def step(self) -> int:
        """Measures and sets the thread count if ``interval`` has passed.

        Returns:
            int: torch's thread count now.
        """
        now = time.monotonic()
        if self._last is not None and now - self._last[0] < self.interval:
            return torch.get_num_threads()
        busy = busy_seconds(self.cpus, self.stat)
        if busy is None:
            return torch.get_num_threads()
        sample = (now, busy, _own_seconds())
        if self._last is not None:
            elapsed = now - self._last[0]
            others = ((sample[1] - self._last[1]) -
                      (sample[2] - self._last[2])) / elapsed
            threads = threads_for_load(others, len(self.cpus),
                                       self.max_threads)
            if threads != torch.get_num_threads():
                torch.set_num_threads(threads)
        self._last = sample
        return torch.get_num_threads()


def governed(items: Iterable,
             governor: Optional[ThreadGovernor] = None) -> Iterator:
    """``items`` one by one, ``governor.step()`` called before the loop's
    body gets each (``items`` as they are without a governor): long loops
    outside the runner's iterations (a self-training round's stages, the
    labelling of a split) follow the load as training does.

    Args:
        items (Iterable): e.g. a progress bar over batches.
        governor (ThreadGovernor, optional): the governor to step.

    Yields:
        the items of ``items``.
    """
    for item in items:
        if governor is not None:
            governor.step()
        yield item
