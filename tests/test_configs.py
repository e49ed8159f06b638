"""Every config parses, and its registered types exist."""
import glob
import os.path as osp

import pytest
from mmengine.config import Config

from projects.maprf.registry import DATASETS, METRICS, MODELS


@pytest.mark.parametrize('path', sorted(
    glob.glob(osp.join(osp.dirname(__file__), '..', 'configs', '**', '*.py'),
              recursive=True)))
def test_config_parses_and_names_registered_types(path):
    cfg = Config.fromfile(path)
    for key in ('train_dataloader', 'val_dataloader'):
        if key in cfg:
            assert DATASETS.get(cfg[key]['dataset']['type']) is not None
    if 'val_evaluator' in cfg:
        assert METRICS.get(cfg.val_evaluator['type']) is not None
    if 'model' in cfg:
        assert MODELS.get(cfg.model['type']) is not None


def test_synthetic_splits():
    cfg = Config.fromfile(osp.join(osp.dirname(__file__), '..', 'configs',
                                   '_base_', 'datasets', 'synthetic.py'))
    assert cfg.train_dataloader.dataset.split == 'train'
    assert cfg.val_dataloader.dataset.split == 'val'
    assert cfg.val_dataloader.dataset.world == cfg.world
