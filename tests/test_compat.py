"""Checkpoint safety and CPU distributed fixes (projects/maprf/compat.py)."""
import functools
import http.server
import json
import socket
import threading
from types import SimpleNamespace

import pytest
import torch
import torch.distributed as torch_dist
from mmengine.config import Config
from mmengine.fileio import BaseStorageBackend
from mmengine.fileio.backends import registry_utils
from mmengine.logging.history_buffer import HistoryBuffer
from mmengine.runner import Runner, load_checkpoint
from mmengine.runner import checkpoint as mmengine_checkpoint
from mmengine.runner.checkpoint import CheckpointLoader

from projects.maprf import compat
from projects.maprf.compat import (UnsafeCheckpointError, adapt_cfg_to_device,
                                   safe_torch_load)
from projects.maprf.models import ToyMapModel
from projects.maprf.models.map_model import ResNet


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


# ---- every CheckpointLoader scheme, served by a local HTTP server ----------

class _QuietHandler(http.server.SimpleHTTPRequestHandler):

    def log_message(self, *args):
        pass


@pytest.fixture
def served(tmp_path, monkeypatch):
    """A folder served on 127.0.0.1 (an OS-chosen port), with a malicious
    ``evil.pth`` and a benign ``good.pth``; torch.hub's cache and
    ``$MMENGINE_HOME`` are temporary folders."""
    root = tmp_path / 'served'
    root.mkdir()
    marker = tmp_path / 'pwned'
    torch.save(
        dict(state_dict={}, meta=WritesAFile(str(marker))),
        str(root / 'evil.pth'))
    weights = {'backbone.w': torch.arange(6.0).view(2, 3)}
    torch.save(dict(state_dict=weights), str(root / 'good.pth'))
    monkeypatch.setenv('TORCH_HOME', str(tmp_path / 'torch_home'))
    monkeypatch.setenv('MMENGINE_HOME', str(tmp_path / 'mmengine_home'))
    monkeypatch.setenv('no_proxy', '127.0.0.1')
    monkeypatch.setenv('NO_PROXY', '127.0.0.1')
    server = http.server.ThreadingHTTPServer(
        ('127.0.0.1', 0),
        functools.partial(_QuietHandler, directory=str(root)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield SimpleNamespace(
            root=root,
            url=f'http://127.0.0.1:{server.server_address[1]}',
            marker=marker,
            weights=weights,
            cache=tmp_path / 'torch_home' / 'hub' / 'checkpoints',
            mmengine_home=tmp_path / 'mmengine_home')
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


def scheme_path(scheme, name, served, monkeypatch):
    """The path that reaches ``served/<name>.pth`` through ``scheme``, with
    the scheme's URL table pointed at the local server."""
    url = f'{served.url}/{name}.pth'
    if scheme == 'http':
        return url
    if scheme in ('torchvision', 'modelzoo'):
        monkeypatch.setattr(mmengine_checkpoint, 'get_torchvision_models',
                            lambda: {name: url})
    elif scheme == 'mmcls':
        monkeypatch.setattr(mmengine_checkpoint, 'get_mmcls_models',
                            lambda: {name: url})
    else:  # open-mmlab, openmmlab: mmengine's user table in $MMENGINE_HOME
        served.mmengine_home.mkdir(exist_ok=True)
        (served.mmengine_home / 'open_mmlab.json').write_text(
            json.dumps({name: url}))
    return f'{scheme}://{name}'


SCHEMES = ('http', 'torchvision', 'modelzoo', 'open-mmlab', 'openmmlab',
           'mmcls')


@pytest.mark.parametrize('scheme', SCHEMES)
def test_scheme_refuses_malicious_download_and_cached_copy(
        scheme, served, monkeypatch):
    path = scheme_path(scheme, 'evil', served, monkeypatch)
    for attempt in ('download', 'cached'):
        with pytest.raises(UnsafeCheckpointError) as info:
            CheckpointLoader.load_checkpoint(path)
        assert 'evil.pth' in str(info.value), attempt
        assert not served.marker.exists(), attempt
        assert (served.cache / 'evil.pth').is_file(), attempt


@pytest.mark.parametrize('scheme', SCHEMES)
def test_scheme_loads_benign_download_then_from_cache(scheme, served,
                                                      monkeypatch):
    path = scheme_path(scheme, 'good', served, monkeypatch)
    expected = served.weights['backbone.w']
    key = 'w' if scheme == 'mmcls' else 'backbone.w'  # mmcls strips it
    loaded = CheckpointLoader.load_checkpoint(path)
    assert torch.equal(loaded['state_dict'][key], expected)
    (served.root / 'good.pth').unlink()  # the server has it no more
    loaded = CheckpointLoader.load_checkpoint(path)
    assert torch.equal(loaded['state_dict'][key], expected)


def test_malicious_file_in_the_hub_cache_is_refused(served):
    served.cache.mkdir(parents=True)
    (served.cache / 'good.pth').write_bytes(
        (served.root / 'evil.pth').read_bytes())
    with pytest.raises(UnsafeCheckpointError):
        CheckpointLoader.load_checkpoint(f'{served.url}/good.pth')
    assert not served.marker.exists()


def test_open_mmlab_file_under_mmengine_home(served):
    served.mmengine_home.mkdir()
    (served.mmengine_home / 'open_mmlab.json').write_text(
        json.dumps(dict(evil='../served/evil.pth', good='../served/good.pth')))
    with pytest.raises(UnsafeCheckpointError):
        CheckpointLoader.load_checkpoint('open-mmlab://evil')
    assert not served.marker.exists()
    loaded = CheckpointLoader.load_checkpoint('openmmlab://good')
    assert torch.equal(loaded['state_dict']['backbone.w'],
                       served.weights['backbone.w'])
    with pytest.raises(KeyError, match='open-mmlab://missing'):
        CheckpointLoader.load_checkpoint('open-mmlab://missing')


class _StandInPetrel(BaseStorageBackend):
    """A Petrel (s3) backend that serves the files of one folder."""
    root = None

    def get(self, filepath):
        return (self.root / filepath.rsplit('/', 1)[-1]).read_bytes()

    def get_text(self, filepath):
        raise NotImplementedError


@pytest.mark.parametrize('prefix', ['s3://bucket/', 'cluster:s3://bucket/',
                                    'petrel://bucket/'])
def test_s3_and_petrel_paths_load_weights_only(prefix, served, monkeypatch):
    monkeypatch.setattr(_StandInPetrel, 'root', served.root)
    monkeypatch.setitem(registry_utils.backends, 'petrel', _StandInPetrel)
    with pytest.raises(UnsafeCheckpointError):
        CheckpointLoader.load_checkpoint(prefix + 'evil.pth')
    assert not served.marker.exists()
    loaded = CheckpointLoader.load_checkpoint(prefix + 'good.pth')
    assert torch.equal(loaded['state_dict']['backbone.w'],
                       served.weights['backbone.w'])


def test_pavi_is_refused():
    with pytest.raises(UnsafeCheckpointError, match='pavi://'):
        CheckpointLoader.load_checkpoint('pavi://some/model.pth')


def test_every_registered_scheme_has_a_safe_loader():
    safe = set(compat._SAFE_LOADERS.values()) | {
        mmengine_checkpoint.load_from_torchvision,
        mmengine_checkpoint.load_from_mmcls
    }
    unsafe = {
        prefix: loader
        for prefix, loader in CheckpointLoader._schemes.items()
        if loader not in safe
    }
    assert not unsafe
    assert mmengine_checkpoint.load_from_http is compat._load_from_http


# ---- load_from, resume and init_cfg Pretrained with a local file ----------

@pytest.fixture
def evil_file(tmp_path):
    marker = tmp_path / 'pwned'
    path = tmp_path / 'evil.pth'
    torch.save(
        dict(
            state_dict=ToyMapModel().state_dict(),
            meta=WritesAFile(str(marker))), str(path))
    return SimpleNamespace(path=str(path), marker=marker)


def runner(tmp_path, name, model=None, **kwargs):
    return Runner(
        model=model or ToyMapModel(),
        work_dir=str(tmp_path / 'work'),
        experiment_name=name,
        default_scope='maprf',
        **kwargs)


@pytest.mark.parametrize('how', ['load_from', 'resume', 'auto_resume'])
def test_runner_refuses_malicious_checkpoint(how, tmp_path, evil_file):
    if how == 'load_from':
        run = runner(tmp_path, how, load_from=evil_file.path)
    elif how == 'resume':
        run = runner(tmp_path, how, load_from=evil_file.path, resume=True)
    else:  # last_checkpoint in the work dir names the file
        (tmp_path / 'work').mkdir()
        (tmp_path / 'work' / 'last_checkpoint').write_text(evil_file.path)
        run = runner(tmp_path, how, resume=True)
    with pytest.raises(UnsafeCheckpointError, match='evil.pth'):
        run.load_or_resume()
    assert not evil_file.marker.exists()


def test_runner_loads_benign_checkpoint(tmp_path):
    source = ToyMapModel(hidden=8)
    path = str(tmp_path / 'good.pth')
    torch.save(dict(state_dict=source.state_dict()), path)
    run = runner(tmp_path, 'benign', ToyMapModel(hidden=8), load_from=path)
    run.load_or_resume()
    for key, value in source.state_dict().items():
        assert torch.equal(run.model.state_dict()[key], value)


@pytest.mark.parametrize('prefix', [None, 'backbone.'])
def test_pretrained_init_cfg_refuses_malicious_checkpoint(prefix, tmp_path):
    marker = tmp_path / 'pwned'
    path = str(tmp_path / 'evil.pth')
    torch.save(
        dict(
            state_dict={'backbone.conv1.weight': torch.zeros(1)},
            meta=WritesAFile(str(marker))), path)
    init_cfg = dict(type='Pretrained', checkpoint=path)
    if prefix:
        init_cfg['prefix'] = prefix
    backbone = ResNet(depth=18, base_channels=8, init_cfg=init_cfg)
    with pytest.raises(UnsafeCheckpointError):
        backbone.init_weights()
    assert not marker.exists()


def test_pretrained_init_cfg_through_torchvision_scheme(served, monkeypatch):
    source = ResNet(depth=18, base_channels=8)
    torch.save(source.state_dict(), str(served.root / 'resnet.pth'))
    path = scheme_path('torchvision', 'resnet', served, monkeypatch)
    backbone = ResNet(
        depth=18,
        base_channels=8,
        init_cfg=dict(type='Pretrained', checkpoint=path))
    backbone.init_weights()
    for key, value in source.state_dict().items():
        assert torch.equal(backbone.state_dict()[key], value)
    evil = scheme_path('torchvision', 'evil', served, monkeypatch)
    backbone = ResNet(
        depth=18,
        base_channels=8,
        init_cfg=dict(type='Pretrained', checkpoint=evil))
    with pytest.raises(UnsafeCheckpointError):
        backbone.init_weights()
    assert not served.marker.exists()
