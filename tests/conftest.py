import gzip
import json
import os
import os.path as osp
import sys

import pytest

ROOT = osp.dirname(osp.dirname(osp.abspath(__file__)))
METRIC_CASES = osp.join(ROOT, 'tests', 'data', 'metric_cases')
AV2_LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'

# Test helpers (e.g. the reference protocol) import as plain modules.
sys.path.insert(0, osp.join(ROOT, 'tests', 'evaluation'))


@pytest.fixture(scope="session")
def repo_root():
    return ROOT


@pytest.fixture
def metric_case():
    """Paths and expected results of a shared metric test vector."""

    def get(name):
        with gzip.open(osp.join(METRIC_CASES, f'{name}_expected.json.gz'),
                       'rt') as f:
            expected = json.load(f)
        return (osp.join(METRIC_CASES, f'{name}_pred.json.gz'),
                osp.join(METRIC_CASES, f'{name}_gt.json.gz'), expected)

    return get


@pytest.fixture(scope='session')
def av2_log():
    """The real Argoverse 2 fixture log's folder, with its two LiDAR
    sweeps (tests/data/av2/README.md)."""
    return osp.join(ROOT, 'tests', 'data', 'av2', AV2_LOG_ID)


@pytest.fixture(scope='session')
def av2_root(tmp_path_factory, av2_log):
    """A dataset root with the fixture log in val/ (a symlink into the
    read-only fixture)."""
    pytest.importorskip('av2')
    root = tmp_path_factory.mktemp('av2_root')
    os.makedirs(root / 'val')
    os.symlink(av2_log, root / 'val' / AV2_LOG_ID)
    return str(root)


@pytest.fixture(scope='session')
def nuscenes_root(tmp_path_factory):
    """A nuScenes root around the real scene-0061 keyframe, with a small
    one-north map expansion (``tests/nuscenes_layout.py``)."""
    from nuscenes_layout import make_nuscenes_root
    return make_nuscenes_root(tmp_path_factory.mktemp('nuscenes_root'))


@pytest.fixture(scope='session')
def round_inputs(tmp_path_factory, repo_root):
    """Inputs of a self-training round: a one-scene hilly world of 20
    frames without its GT, and map-model weights (the tiny MapQR's
    initialisation: what is tested is the round, not the model)."""
    import shutil

    import torch
    from mmengine.config import Config

    from projects.maprf.data_preparation import prepare_synthetic
    from projects.maprf.registry import MODELS
    base = tmp_path_factory.mktemp('nerf_round')
    root = str(base / 'world')
    prepare_synthetic(dict(data_root=root, world=dict(frames=20),
                           scenes=dict(train=1, val=1)))
    shutil.rmtree(osp.join(root, 'gt'))
    torch.manual_seed(0)
    model = MODELS.build(Config.fromfile(osp.join(
        repo_root, 'configs/mapqr/mapqr_tiny_synthetic_ipm.py')).model)
    checkpoint = str(base / 'round0.pth')
    torch.save(dict(state_dict=model.state_dict(), meta={}), checkpoint)
    return root, checkpoint
