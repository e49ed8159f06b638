"""Work that the processes of one run share without a barrier: which
process this is, waiting for files that others write, and forked workers
that share a one-process run's per-scene CPU work.

Long work done by some processes (generating a dataset, making a label
set) is split by scene among all processes; each writes its part
atomically, and whoever needs the whole polls for it. No process waits at
a collective for work of unbounded length, so no process-group timeout can
expire, and the same code runs before the process group exists (under
``torchrun`` or Slurm, every process starts the tool at once).
"""
import ctypes
import multiprocessing
import os
import signal
import time
import traceback
from typing import Callable, List, Optional, Sequence, Tuple, TypeVar

import torch
from mmengine.dist import get_dist_info, is_distributed
from mmengine.logging import print_log

from .thread_governor import process_cpus

__all__ = ['process_rank', 'run_shares', 'scene_workers', 'share_items',
           'wait_until']

T = TypeVar('T')

#: the most workers chosen without being asked (each holds its own copy
#: of what it changes of the parent's memory)
MAX_AUTO_WORKERS = 8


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


def scene_workers(requested: Optional[int] = None) -> int:
    """The processes that share a one-process run's per-scene CPU work
    (:func:`run_shares`): ``requested``, or where None one per core this
    process may use: the least of its cores (:func:`process_cpus`),
    torch's thread count now (``OMP_NUM_THREADS``, or what the thread
    governor left) and :data:`MAX_AUTO_WORKERS`; 1 in a run of several
    processes, whose ranks share the scenes already.

    Args:
        requested (int, optional): a config's ``scene_workers``.

    Raises:
        ValueError: ``requested`` is not a positive integer.
    """
    if requested is not None and (isinstance(requested, bool)
                                  or not isinstance(requested, int)
                                  or requested < 1):
        raise ValueError(f'scene_workers must be a positive integer or '
                         f'None (the cores), got {requested!r}')
    if process_rank()[1] > 1:
        return 1
    if requested is None:
        return max(1, min(MAX_AUTO_WORKERS, len(process_cpus()),
                          torch.get_num_threads()))
    return requested


_PR_SET_PDEATHSIG = 1


def _die_with(parent: int) -> None:
    """Makes this process get SIGKILL when the thread that forked it
    ends (``run_shares`` waits for its workers in that thread, so that is
    when ``parent`` ends), so a killed run leaves no worker behind (Linux
    ``prctl``; elsewhere nothing happens)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG,
                                                signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # it ended before the call
        os._exit(1)


def _share(work: Callable, rank: int, workers: int, parent: int,
           conn) -> None:
    """A forked worker's body: ``work(rank, workers)`` with one torch
    thread (GNU OpenMP's thread pool does not survive a fork), its result
    or its exception sent back through ``conn``."""
    _die_with(parent)
    torch.set_num_threads(1)
    try:
        result = (True, work(rank, workers))
    except BaseException as e:  # noqa: B902 (sent to the parent)
        result = (False, (e, traceback.format_exc()))
    try:
        conn.send(result)
    except Exception:  # noqa: B902 (a result or an error that won't pickle)
        conn.send((False, (None, ''.join(
            ([result[1][1]] if not result[0] else [])
            + [traceback.format_exc()]))))
    conn.close()


def _with_traceback(error: BaseException, text: str) -> BaseException:
    """``error`` carrying a worker's traceback ``text``: as a note (Python
    3.11), else as its cause."""
    if hasattr(error, 'add_note'):
        error.add_note(text)
    else:
        error.__cause__ = RuntimeError(text)
    return error


def run_shares(work: Callable[[int, int], T], workers: int) -> List[T]:
    """``work(k, workers)`` for every ``k < workers`` at once: share 0 in
    this process with ``torch.get_num_threads() // workers`` threads (at
    least 1) meanwhile, the others in forked processes with one thread
    each. The shares coordinate through files as the ranks of a run do
    (e.g. :func:`write_label_set`); none may wait for another's work. Each
    worker holds its own copy of the memory it writes to. A forked worker
    must not use CUDA where this process has.

    Args:
        work (callable): ``work(share, shares)`` -> a small, picklable
            result (counts, JSON-ready data; the work itself goes to
            files).
        workers (int): the processes.

    Returns:
        list: the results, in share order.

    Raises:
        the first failed share's exception (with the worker's traceback
        as a note), once share 0 is done and every worker ended; a worker
        that died without a word, or whose result does not pickle, gives
        a RuntimeError.
    """
    if workers <= 1:
        return [work(0, 1)]
    context = multiprocessing.get_context('fork')
    threads = torch.get_num_threads()
    children, parent = [], os.getpid()
    try:
        for k in range(1, workers):
            receive, send = context.Pipe(duplex=False)
            child = context.Process(target=_share, daemon=True,
                                    args=(work, k, workers, parent, send))
            child.start()
            send.close()
            children.append((child, receive))
        torch.set_num_threads(max(1, threads // workers))
        results = [work(0, workers)]
        failures = []
        for k, (child, receive) in enumerate(children, 1):
            try:
                ok, value = receive.recv()
            except EOFError:
                child.join()
                ok, value = False, (RuntimeError(
                    f'worker {k} of {workers} ended with exit code '
                    f'{child.exitcode} and no result'), '')
            except Exception:  # noqa: B902 (an error that won't unpickle)
                ok, value = False, (None, traceback.format_exc())
            child.join()
            if ok:
                results.append(value)
            else:
                failures.append((k, value))
        if failures:
            k, (error, text) = failures[0]
            if error is None:
                error = RuntimeError(f'worker {k} of {workers} failed')
            raise _with_traceback(error, f'in worker {k} of {workers}:\n'
                                  f'{text}')
        return results
    finally:
        torch.set_num_threads(threads)
        for child, _ in children:
            if child.is_alive():
                child.kill()
            child.join()


def share_items(work: Callable[[list, int], T], items: Sequence,
                workers: int) -> List[T]:
    """``work(items[k::n], k)`` for each of the ``n`` shares of ``items``
    at once (:func:`run_shares`), ``n`` the least of ``workers`` and the
    items (at least 1: a share without items forks no worker).

    Args:
        work (callable): ``work(mine, share)`` -> a small, picklable
            result; share 0 runs in this process.
        items (Sequence): e.g. the unfinished scenes.
        workers (int): the most processes.

    Returns:
        list: the results, in share order.
    """
    return run_shares(lambda k, n: work(list(items[k::n]), k),
                      max(1, min(workers, len(items))))
