"""The few fixes mmengine 0.10.7 needs on current torch (2.13), applied once
when ``projects.maprf`` is imported.

1. **Safe checkpoints.** mmengine loads checkpoints with a bare
   ``torch.load``, which on torch >= 2.6 refuses its own checkpoints
   (``weights_only=True`` by default) and, with ``weights_only=False``, would
   run any code a crafted file carries. MapRF loads every checkpoint with
   ``weights_only=True`` and allow-lists exactly the objects that mmengine
   checkpoints contain: its ``HistoryBuffer`` (the logged scalars), numpy
   arrays, numeric dtypes and scalars, and ``getattr`` restricted to the
   statistics methods of ``HistoryBuffer``. Anything else is refused with
   :class:`UnsafeCheckpointError`, before any of it runs.
2. **Distributed on CPU.** mmengine always calls ``torch.cuda.set_device``
   and defaults to NCCL. Without CUDA, MapRF initialises the process group
   with gloo; with CUDA, mmengine's own path (NCCL) is unchanged.
   :func:`adapt_cfg_to_device` gives such runs the DDP wrapper settings that
   work on CPU (no ``device_ids``); the tools call it.
"""
import functools
import os.path as osp
import pickle

import numpy as np
import torch
import torch.distributed as dist
import mmengine.dist as mmengine_dist
from mmengine.dist import utils as dist_utils
from mmengine.logging.history_buffer import HistoryBuffer
from mmengine.runner import checkpoint as mmengine_checkpoint
from mmengine.runner import runner as mmengine_runner
from mmengine.runner.checkpoint import CheckpointLoader

__all__ = [
    'UnsafeCheckpointError', 'safe_torch_load', 'adapt_cfg_to_device',
    'apply_patches', 'finish_dist'
]


class UnsafeCheckpointError(pickle.UnpicklingError):
    """A checkpoint holds objects outside the allow-list; nothing of it ran."""


_STATISTICS = ('min', 'max', 'current', 'mean')


def _history_buffer_getattr(obj, name):
    """``getattr`` as pickle uses it for ``HistoryBuffer``'s statistics
    methods (``HistoryBuffer.mean`` and friends), and for nothing else."""
    if obj is HistoryBuffer and (name in _STATISTICS or
                                 name in HistoryBuffer._statistics_methods):
        return getattr(HistoryBuffer, name)
    raise UnsafeCheckpointError(
        f'refused getattr({obj!r}, {name!r}): only statistics methods of '
        'HistoryBuffer may be looked up in a checkpoint')


# Pickled dtypes are instances of these classes (numpy >= 1.25).
_NUMERIC_DTYPES = '?bBhHiIlLqQefdgFD'


def _safe_globals():
    multiarray = np._core.multiarray
    return [
        HistoryBuffer,
        np.ndarray,
        np.dtype,
        (multiarray._reconstruct, 'numpy._core.multiarray._reconstruct'),
        (multiarray.scalar, 'numpy._core.multiarray.scalar'),
        (multiarray._reconstruct, 'numpy.core.multiarray._reconstruct'),
        (multiarray.scalar, 'numpy.core.multiarray.scalar'),
        (_history_buffer_getattr, 'builtins.getattr'),
    ] + [type(np.dtype(code)) for code in _NUMERIC_DTYPES]


def safe_torch_load(file, map_location=None):
    """``torch.load`` that never unpickles arbitrary objects.

    Args:
        file (str | file-like): the checkpoint.
        map_location: as for :func:`torch.load`.

    Returns:
        The loaded object (tensors, containers, numpy arrays and mmengine
        ``HistoryBuffer`` objects only).

    Raises:
        UnsafeCheckpointError: the file references any other global (a class
            or function); the message names the file and the global.
    """
    name = file if isinstance(file, str) else getattr(file, 'name', '<file>')
    try:
        with torch.serialization.safe_globals(_safe_globals()):
            return torch.load(file, map_location=map_location,
                              weights_only=True)
    except pickle.UnpicklingError as e:
        raise UnsafeCheckpointError(
            f'{name}: refused to load this checkpoint: it references objects '
            'outside the allow-list of tensors, containers, numpy arrays and '
            'mmengine HistoryBuffer, and loading it could run code from the '
            f'file. Nothing of it was executed. Details: {e}') from None


def _load_from_local(filename, map_location):
    filename = osp.expanduser(filename)
    if not osp.isfile(filename):
        raise FileNotFoundError(f'{filename} can not be found.')
    return safe_torch_load(filename, map_location=map_location)


def _load_from_http(filename, map_location=None, model_dir=None):
    return torch.hub.load_state_dict_from_url(
        filename,
        model_dir=model_dir,
        map_location=map_location,
        weights_only=True)


def _gloo_without_cuda(init_dist):
    """Wraps mmengine's ``init_dist``: without CUDA, use gloo and skip
    ``torch.cuda.set_device``; with CUDA, call it unchanged."""

    @functools.wraps(init_dist)
    def wrapped(launcher, backend='nccl', init_backend='torch', **kwargs):
        if torch.cuda.is_available():
            return init_dist(launcher, backend, init_backend, **kwargs)
        set_device = torch.cuda.set_device
        torch.cuda.set_device = lambda device: None
        try:
            return init_dist(launcher, 'gloo', init_backend, **kwargs)
        finally:
            torch.cuda.set_device = set_device

    wrapped.maprf_patched = True
    return wrapped


def adapt_cfg_to_device(cfg):
    """Makes a distributed config run on CPU processes when there is no
    CUDA: the DDP wrapper gets no device ids and no buffer broadcast in
    forward (mmengine's default passes ``device_ids=[LOCAL_RANK]``, which
    DDP rejects for CPU modules). A config that sets ``model_wrapper_cfg``
    itself, or runs with CUDA or without a launcher, is left as it is.

    Args:
        cfg (Config): a runner config with ``launcher`` set.

    Returns:
        Config: the same object.
    """
    if (cfg.get('launcher', 'none') != 'none' and not torch.cuda.is_available()
            and cfg.get('model_wrapper_cfg') is None):
        cfg.model_wrapper_cfg = dict(
            type='MMDistributedDataParallel',
            device_ids=None,
            forward_sync_buffers=False)
    return cfg


def finish_dist():
    """Ends the distributed process group after a finished run: every
    rank waits for the others, then the group is destroyed, so no gloo
    thread is still running when the interpreter exits (which can abort a
    process with 'terminate called without an active exception'). Does
    nothing outside a distributed run."""
    if dist.is_available() and dist.is_initialized():
        dist.barrier()
        dist.destroy_process_group()


def apply_patches():
    """Applies the fixes above; idempotent."""
    CheckpointLoader.register_scheme(
        prefixes='', loader=_load_from_local, force=True)
    CheckpointLoader.register_scheme(
        prefixes=('http://', 'https://'), loader=_load_from_http, force=True)
    mmengine_checkpoint.load_from_local = _load_from_local
    if not getattr(dist_utils.init_dist, 'maprf_patched', False):
        init_dist = _gloo_without_cuda(dist_utils.init_dist)
        for module in (dist_utils, mmengine_dist, mmengine_runner):
            module.init_dist = init_dist
