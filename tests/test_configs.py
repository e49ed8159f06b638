"""Every config parses, and its registered types exist."""
import glob
import os.path as osp

import pytest
from mmengine.config import Config

from projects.maprf.registry import (DATASETS, HOOKS, LABEL_GENERATORS,
                                     MATCHERS, METRICS, MODELS)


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


@pytest.mark.parametrize('path', sorted(
    glob.glob(osp.join(osp.dirname(__file__), '..', 'configs', '**', '*.py'),
              recursive=True)))
def test_only_the_fully_supervised_configs_train_on_the_gt(path):
    """The firewall in the configs: a training set is ``supervised`` (may
    be the GT) exactly in the ``*_gt.py`` configs, whatever a config
    inherits (the weak ones derive from them)."""
    cfg = Config.fromfile(path)
    if 'train_dataloader' not in cfg:
        return
    dataset = cfg.train_dataloader.dataset
    supervised = bool(dataset.get('supervised', False))
    assert supervised == path.endswith('_gt.py'), path
    if not supervised and dataset.get('label_file'):
        assert '/gt/' not in dataset.label_file, path


def test_synthetic_splits():
    cfg = Config.fromfile(osp.join(osp.dirname(__file__), '..', 'configs',
                                   '_base_', 'datasets', 'synthetic.py'))
    assert cfg.train_dataloader.dataset.split == 'train'
    assert cfg.val_dataloader.dataset.split == 'val'
    assert cfg.val_dataloader.dataset.world == cfg.world


CONFIGS = osp.join(osp.dirname(__file__), '..', 'configs')
MAPRF = sorted(glob.glob(osp.join(CONFIGS, 'maprf_*.py')) + glob.glob(
    osp.join(CONFIGS, 'maprf', 'ablations', '*.py')))


def _flat(d, prefix=''):
    out = {}
    for key, value in d.items():
        if isinstance(value, dict):
            out.update(_flat(value, f'{prefix}{key}.'))
        else:
            out[f'{prefix}{key}'] = value
    return out


@pytest.mark.parametrize('path', MAPRF, ids=osp.basename)
def test_maprf_configs_name_their_rounds(path):
    cfg = Config.fromfile(path)
    hook = HOOKS.build(cfg.custom_hooks[0])
    assert type(hook).__name__ == 'SelfTrainingHook'
    assert cfg.train_cfg.max_epochs == hook.last_epoch(hook.rounds)
    spec = cfg.self_training
    assert MATCHERS.get(spec.matcher['type']) is not None
    assert LABEL_GENERATORS.get(spec.labeler['type']) is not None
    assert MODELS.get(spec.nerf['type']) is not None


@pytest.mark.parametrize('path', sorted(glob.glob(
    osp.join(CONFIGS, 'maprf', 'ablations', '*.py'))), ids=osp.basename)
def test_an_ablation_changes_one_field_of_its_base(path):
    base = _flat(Config.fromfile(osp.join(CONFIGS, 'maprf_synthetic.py'))
                 .self_training.to_dict())
    ablation = _flat(Config.fromfile(path).self_training.to_dict())
    changed = {k for k in base.keys() | ablation.keys()
               if base.get(k) != ablation.get(k)}
    sections = {k.split('.')[0] for k in changed}
    assert len(sections) == 1, changed  # one component, whole or a field
