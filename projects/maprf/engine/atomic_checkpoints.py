"""Atomic checkpoint writing: a save killed half-way leaves the previous
file whole, and ``last_checkpoint`` always names a complete checkpoint.

mmengine writes a checkpoint with ``save_checkpoint`` (``torch.save`` into
memory, then its file backend's ``put``) and then
``CheckpointHook`` writes ``work_dir/last_checkpoint`` with a bare
``open(..., 'w')``. :func:`make_checkpoint_writes_atomic` makes both
atomic; ``projects.maprf`` calls it when imported.
"""
import builtins

import torch
from mmengine.fileio import register_backend
from mmengine.hooks import checkpoint_hook

from ..utils import atomic_write
from .atomic_local_backend import AtomicLocalBackend

__all__ = ['save_checkpoint_atomic', 'make_checkpoint_writes_atomic']


def save_checkpoint_atomic(obj, path):
    """Saves ``obj`` with :func:`torch.save` into a temporary file beside
    ``path``, then renames it onto ``path`` (atomic on POSIX): a crash
    leaves the previous ``path`` as it was. Load it with
    :func:`projects.maprf.compat.safe_torch_load` (so keep to tensors,
    containers, numpy arrays and numbers).

    Args:
        obj: what to save (e.g. a dict of state dicts).
        path (str): the destination file; its folder is created if missing.
    """
    with atomic_write(path, 'wb') as f:
        torch.save(obj, f)


def _open_writing_atomically(file, mode='r', **kwargs):
    """``open`` as mmengine's ``checkpoint_hook`` module sees it: a file
    opened with mode ``'w'`` or ``'wb'`` is written atomically (it is the
    ``last_checkpoint`` pointer); other modes open as usual."""
    if mode in ('w', 'wb'):
        return atomic_write(file, mode, **kwargs)
    return builtins.open(file, mode, **kwargs)


def make_checkpoint_writes_atomic():
    """Registers :class:`AtomicLocalBackend` as mmengine's local file
    backend (``epoch_N.pth``, ``iter_N.pth``, ``best_*.pth`` and any other
    ``put`` to a local path) and binds ``open`` in mmengine's
    ``checkpoint_hook`` module to an atomic writer (``last_checkpoint``).
    Idempotent. Not covered: writes through the deprecated
    ``file_client_args`` (mmengine's ``FileClient``)."""
    register_backend('local', AtomicLocalBackend, force=True, prefixes='')
    checkpoint_hook.open = _open_writing_atomically
