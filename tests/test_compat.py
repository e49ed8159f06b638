"""Checkpoint safety and CPU distributed fixes (projects/maprf/compat.py)."""
import socket

import pytest
import torch
import torch.distributed as torch_dist
from mmengine.config import Config
from mmengine.logging.history_buffer import HistoryBuffer
from mmengine.runner import load_checkpoint
from mmengine.runner.checkpoint import CheckpointLoader

from projects.maprf.compat import (UnsafeCheckpointError, adapt_cfg_to_device,
                                   safe_torch_load)
from projects.maprf.models import ToyMapModel


class WritesAFile:
    """Unpickling this would create ``path``."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, 'w'))


class LooksUpInit:
    """Unpickling this would call getattr on HistoryBuffer's internals."""

    def __reduce__(self):
        return (getattr, (HistoryBuffer, '__init__'))


def test_malicious_checkpoint_is_refused_and_runs_nothing(tmp_path):
    marker = tmp_path / 'pwned'
    path = str(tmp_path / 'evil.pth')
    torch.save(dict(state_dict={}, meta=WritesAFile(str(marker))), path)
    model = ToyMapModel()
    for load in (lambda: load_checkpoint(model, path),
                 lambda: CheckpointLoader.load_checkpoint(path),
                 lambda: safe_torch_load(path)):
        with pytest.raises(UnsafeCheckpointError) as info:
            load()
        assert path in str(info.value)
        assert not marker.exists()


def test_getattr_is_limited_to_history_buffer_statistics(tmp_path):
    path = str(tmp_path / 'evil.pth')
    torch.save(dict(state_dict={}, meta=LooksUpInit()), path)
    with pytest.raises(UnsafeCheckpointError):
        safe_torch_load(path)


def test_mmengine_checkpoint_contents_load(tmp_path):
    import numpy as np
    buffer = HistoryBuffer()
    for v in (1.0, 2.0, 3.0):
        buffer.update(v)
    path = str(tmp_path / 'ok.pth')
    torch.save(
        dict(
            state_dict=ToyMapModel().state_dict(),
            meta=dict(seed=np.int64(3), arr=np.arange(3.0)),
            message_hub=dict(log_scalars={'train/loss': buffer})), path)
    loaded = safe_torch_load(path)
    assert loaded['message_hub']['log_scalars']['train/loss'].mean() == 2.0
    assert loaded['meta']['arr'].tolist() == [0.0, 1.0, 2.0]


@pytest.mark.skipif(torch.cuda.is_available(), reason='CPU-only check')
def test_init_dist_uses_gloo_without_cuda(monkeypatch):
    from mmengine.dist import init_dist
    monkeypatch.setenv('RANK', '0')
    monkeypatch.setenv('LOCAL_RANK', '0')
    monkeypatch.setenv('WORLD_SIZE', '1')
    monkeypatch.setenv('MASTER_ADDR', '127.0.0.1')
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    monkeypatch.setenv('MASTER_PORT', str(port))
    init_dist('pytorch', backend='nccl')
    try:
        assert torch_dist.get_backend() == 'gloo'
        assert torch_dist.get_world_size() == 1
    finally:
        torch_dist.destroy_process_group()


def test_adapt_cfg_to_device():
    cfg = adapt_cfg_to_device(Config(dict(launcher='pytorch')))
    if torch.cuda.is_available():
        assert cfg.get('model_wrapper_cfg') is None
    else:
        assert cfg.model_wrapper_cfg.device_ids is None
    assert adapt_cfg_to_device(Config(dict(launcher='none'))).get(
        'model_wrapper_cfg') is None
    own = dict(type='MMDistributedDataParallel', find_unused_parameters=True)
    cfg = adapt_cfg_to_device(
        Config(dict(launcher='pytorch', model_wrapper_cfg=own)))
    assert cfg.model_wrapper_cfg.find_unused_parameters
