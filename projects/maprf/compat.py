"""The few fixes mmengine 0.10.7 needs on current torch (2.13), applied once
when ``projects.maprf`` is imported.

1. **Safe checkpoints.** mmengine loads checkpoints with a bare
   ``torch.load`` (or torch.hub's loader, which unpickles fully by
   default), which on torch >= 2.6 refuses mmengine's own checkpoints and,
   with ``weights_only=False``, would run any code a crafted file carries.
   MapRF loads every checkpoint with ``weights_only=True`` and allow-lists
   exactly the objects that mmengine checkpoints contain: its
   ``HistoryBuffer`` (the logged scalars), numpy arrays, numeric dtypes and
   scalars, and ``getattr`` restricted to the statistics methods of
   ``HistoryBuffer``. Anything else is refused with
   :class:`UnsafeCheckpointError`, before any of it runs. Every scheme of
   mmengine's ``CheckpointLoader`` goes through this loader:

   - local paths (``load_from``, ``resume``, ``init_cfg=dict(type=
     'Pretrained')``, ``load_checkpoint``);
   - ``http://`` and ``https://``: downloaded into torch.hub's cache
     (``$TORCH_HOME/hub/checkpoints``), rank 0 first; a file already cached
     is checked like a fresh one;
   - ``torchvision://`` (and ``modelzoo://``) and ``mmcls://``: mmengine's
     own loaders, which look the name up in their URL tables and call the
     module's ``load_from_http``, here replaced by the safe one;
   - ``open-mmlab://`` (and ``openmmlab://``): the name is looked up in
     mmengine's table (``mmengine/hub/openmmlab.json`` updated by
     ``$MMENGINE_HOME/open_mmlab.json``, deprecated names renamed) and the
     URL or the file under ``$MMENGINE_HOME`` goes through the safe loader;
   - ``s3://`` and ``petrel://``: the bytes come from mmengine's Petrel
     file backend and are unpickled by the safe loader;
   - ``pavi://`` is refused (mmengine's loader unpickles the download fully;
     download the file and load it by its local path).
2. **Distributed on CPU.** mmengine always calls ``torch.cuda.set_device``
   and defaults to NCCL. Without CUDA, MapRF initialises the process group
   with gloo; with CUDA, mmengine's own path (NCCL) is unchanged.
   :func:`adapt_cfg_to_device` gives such runs the DDP wrapper settings that
   work on CPU (no ``device_ids``); the tools call it.

Atomic checkpoint writes are made in :mod:`projects.maprf.engine`.
"""
import contextlib
import functools
import io
import logging
import os.path as osp
import pickle

import numpy as np
import torch
import torch.distributed as dist
import mmengine.dist as mmengine_dist
from mmengine.dist import get_dist_info
from mmengine.dist import utils as dist_utils
from mmengine.fileio import get_file_backend
from mmengine.logging import print_log
from mmengine.logging.history_buffer import HistoryBuffer
from mmengine.runner import checkpoint as mmengine_checkpoint
from mmengine.runner import runner as mmengine_runner
from mmengine.runner.checkpoint import CheckpointLoader

__all__ = [
    'UnsafeCheckpointError', 'safe_torch_load', 'adapt_cfg_to_device',
    'apply_patches', 'finish_dist'
]


class UnsafeCheckpointError(pickle.UnpicklingError):
    """MapRF refused a checkpoint: it holds objects outside the allow-list,
    or it comes through a scheme whose loader would unpickle it fully
    (``pavi://``). Nothing of it ran."""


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


@contextlib.contextmanager
def _weights_only(name):
    """Within this context ``torch.load(weights_only=True)`` accepts the
    allow-list; a refusal becomes :class:`UnsafeCheckpointError` naming
    ``name`` (the file or URL)."""
    try:
        with torch.serialization.safe_globals(_safe_globals()):
            yield
    except pickle.UnpicklingError as e:
        raise UnsafeCheckpointError(
            f'{name}: refused to load this checkpoint: it references objects '
            'outside the allow-list of tensors, containers, numpy arrays and '
            'mmengine HistoryBuffer, and loading it could run code from the '
            f'file. Nothing of it was executed. Details: {e}') from None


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
    with _weights_only(name):
        return torch.load(file, map_location=map_location, weights_only=True)


def _load_from_local(filename, map_location):
    filename = osp.expanduser(filename)
    if not osp.isfile(filename):
        raise FileNotFoundError(f'{filename} can not be found.')
    return safe_torch_load(filename, map_location=map_location)


def _load_from_http(filename, map_location=None, model_dir=None):
    """Downloads ``filename`` (a URL) into torch.hub's cache (``model_dir``,
    by default ``<torch.hub.get_dir()>/checkpoints``), rank 0 first, and
    loads the cached file weights-only, whether it was just downloaded or
    already there."""
    model_dir = model_dir or osp.join(torch.hub.get_dir(), 'checkpoints')
    rank, world_size = get_dist_info()
    if rank > 0:
        dist.barrier()  # rank 0 downloads first
    with _weights_only(f'{filename} (cached in {model_dir})'):
        checkpoint = torch.hub.load_state_dict_from_url(
            filename,
            model_dir=model_dir,
            map_location=map_location,
            weights_only=True)
    if rank == 0 and world_size > 1:
        dist.barrier()
    return checkpoint


def _load_from_openmmlab(filename, map_location=None):
    """``open-mmlab://NAME`` or ``openmmlab://NAME``: NAME's entry in
    mmengine's URL table, a URL or a file under ``$MMENGINE_HOME``."""
    name = filename.split('://', 1)[1]
    renamed = mmengine_checkpoint.get_deprecated_model_names().get(name)
    if renamed is not None:
        print_log(
            f'{filename} is deprecated in favour of {renamed}',
            logger='current',
            level=logging.WARNING)
        name = renamed
    urls = mmengine_checkpoint.get_external_models()
    if name not in urls:
        raise KeyError(
            f'{filename}: no model {name!r} in the open-mmlab table '
            '(mmengine/hub/openmmlab.json and '
            f'{mmengine_checkpoint._get_mmengine_home()}/open_mmlab.json)')
    url = urls[name]
    if url.startswith(('http://', 'https://')):
        return _load_from_http(url, map_location=map_location)
    return _load_from_local(
        osp.join(mmengine_checkpoint._get_mmengine_home(), url), map_location)


def _load_from_petrel(filename, map_location=None, backend='petrel'):
    """``s3://`` and ``petrel://`` paths: the bytes from mmengine's file
    backend ``backend``, loaded weights-only."""
    data = get_file_backend(
        filename, backend_args=dict(backend=backend)).get(filename)
    with _weights_only(filename), io.BytesIO(data) as buffer:
        return torch.load(
            buffer, map_location=map_location, weights_only=True)


def _refuse_pavi(filename, map_location=None):
    raise UnsafeCheckpointError(
        f'{filename}: MapRF does not load pavi:// checkpoints: mmengine\'s '
        'pavi loader unpickles the downloaded file fully, so a crafted file '
        'could run code. Download it and load it by its local path, which '
        'is loaded weights-only.')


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
    DDP rejects for CPU modules), and the config's
    ``find_unused_parameters`` as mmengine's default wrapper would have
    it. A config that sets ``model_wrapper_cfg``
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
            forward_sync_buffers=False,
            find_unused_parameters=cfg.get('find_unused_parameters', False))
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


# CheckpointLoader prefixes (mmengine's exact keys) and MapRF's loaders.
_SAFE_LOADERS = {
    ('', ): _load_from_local,
    ('http://', 'https://'): _load_from_http,
    ('open-mmlab://', 'openmmlab://'): _load_from_openmmlab,
    (r'(\S+\:)?s3://', r'(\S+\:)?petrel://'): _load_from_petrel,
    ('pavi://', ): _refuse_pavi,
}


def apply_patches():
    """Applies the fixes above; idempotent."""
    for prefixes, loader in _SAFE_LOADERS.items():
        CheckpointLoader.register_scheme(
            prefixes=prefixes, loader=loader, force=True)
    # mmengine's torchvision:// (modelzoo://) and mmcls:// loaders call
    # these module functions.
    mmengine_checkpoint.load_from_local = _load_from_local
    mmengine_checkpoint.load_from_http = _load_from_http
    if not getattr(dist_utils.init_dist, 'maprf_patched', False):
        init_dist = _gloo_without_cuda(dist_utils.init_dist)
        for module in (dist_utils, mmengine_dist, mmengine_runner):
            module.init_dist = init_dist
