"""Every config parses and builds what it names: the model, optimizer
and schedules, hooks, transforms, evaluators and the self-training
components are built; the datasets and samplers (which need data) have
their keyword arguments checked against their classes' signatures."""
import glob
import inspect
import json
import os.path as osp

import pytest
import torch
from mmengine.config import Config
from mmengine.optim import build_optim_wrapper
from mmengine.registry import init_default_scope

from projects.maprf.data_preparation.synthetic import WorldSettings
from projects.maprf.registry import (DATA_SAMPLERS, DATASETS, HOOKS,
                                     LABEL_GENERATORS, LOG_PROCESSORS,
                                     MATCHERS, METRICS, MODELS,
                                     PARAM_SCHEDULERS, TRANSFORMS,
                                     WEIGHT_INITIALIZERS)
from projects.maprf.self_training import SelfTrainingSettings
from projects.maprf.self_training.stages import train_nerf

ALL_CONFIGS = sorted(
    glob.glob(osp.join(osp.dirname(__file__), '..', 'configs', '**', '*.py'),
              recursive=True))


def _type_paths(value, path=''):
    """Where the config has a dict with a ``type`` (``a.b[0].c``)."""
    if isinstance(value, dict):
        if 'type' in value:
            yield path
        for key, item in value.items():
            yield from _type_paths(item, f'{path}.{key}' if path else key)
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            yield from _type_paths(item, f'{path}[{i}]')


def _unknown_kwargs(cls, kwargs):
    """Keyword arguments no ``__init__`` along the class's MRO takes (one
    with ``**kwargs`` passes the rest on to its parent's)."""
    names = set(kwargs)
    for klass in cls.__mro__:
        if '__init__' not in vars(klass):
            continue
        params = inspect.signature(vars(klass)['__init__']).parameters
        names -= {n for n, p in params.items() if p.kind in (
            p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
        if not any(p.kind == p.VAR_KEYWORD for p in params.values()):
            break
    return names


def _missing_kwargs(cls, kwargs, given=()):
    """Required ``__init__`` arguments the config does not give (besides
    those the runner gives, ``given``)."""
    params = list(inspect.signature(cls.__init__).parameters.values())[1:]
    return {p.name for p in params if p.default is p.empty and p.kind in (
        p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)} - set(kwargs) - set(given)


def _check_signature(registry, cfg, given=()):
    """The registered class of ``cfg['type']`` takes its arguments."""
    cls = registry.get(cfg['type'])
    assert cls is not None, f"{cfg['type']} is not in {registry.name}"
    kwargs = {k: v for k, v in cfg.items() if k != 'type'}
    unknown = _unknown_kwargs(cls, kwargs)
    missing = _missing_kwargs(cls, kwargs, given)
    assert not unknown and not missing, (cls, unknown, missing)


_BUILT_MODELS = {}  # one build per distinct model config


def _model(cfg):
    """The model, built once per distinct config, its parameters on the
    meta device: every constructor runs with the config's arguments, no
    weights are drawn."""
    key = json.dumps(cfg, sort_keys=True, default=str)
    if key not in _BUILT_MODELS:
        with torch.device('meta'):
            _BUILT_MODELS[key] = MODELS.build(cfg)
    return _BUILT_MODELS[key]


@pytest.mark.parametrize('path', ALL_CONFIGS, ids=lambda p: osp.relpath(
    p, osp.join(osp.dirname(__file__), '..', 'configs')))
def test_config_builds_the_components_it_names(path):
    init_default_scope('maprf')
    cfg = Config.fromfile(path).to_dict()
    checked = set()  # the type paths (prefixes) looked at below

    def done(*prefixes):
        checked.update(prefixes)

    if 'model' in cfg:  # every component of the model, built
        model = _model(cfg['model'])
        assert type(model) is MODELS.get(cfg['model']['type'])
        init = cfg['model'].get('backbone', {}).get('init_cfg')
        if init:
            assert WEIGHT_INITIALIZERS.get(init['type']) is not None
        done('model')
    else:  # a schedule alone: a stand-in with a backbone (custom_keys)
        model = torch.nn.ModuleDict(dict(backbone=torch.nn.Linear(2, 2),
                                         head=torch.nn.Linear(2, 2)))
    if 'optim_wrapper' in cfg:
        optim = build_optim_wrapper(model, cfg['optim_wrapper'])
        assert type(optim.optimizer).__name__ == \
            cfg['optim_wrapper']['optimizer']['type']
        done('optim_wrapper')
        schedules = [(f'param_scheduler[{i}]', s) for i, s in
                     enumerate(cfg.get('param_scheduler') or [])]
        for i, hook in enumerate(cfg.get('custom_hooks') or []):
            schedules += [
                (f'custom_hooks[{i}].round_param_scheduler[{j}]', s)
                for j, s in enumerate(hook.get('round_param_scheduler') or [])]
        for where, schedule in schedules:
            built = PARAM_SCHEDULERS.build(schedule, default_args=dict(
                optimizer=optim, epoch_length=10))
            assert type(built).__name__ == schedule['type']
            done(where)
    for name in ('train', 'val', 'test'):
        loader = cfg.get(f'{name}_dataloader')
        if not loader:
            continue
        dataset = loader['dataset']
        _check_signature(DATASETS, dataset)
        if 'world' in dataset:  # the synthetic world's settings
            WorldSettings(**dataset['world'])
        for transform in dataset.get('pipeline') or []:
            assert type(TRANSFORMS.build(transform)).__name__ == \
                transform['type']
        done(f'{name}_dataloader.dataset')
        if 'sampler' in loader:
            _check_signature(DATA_SAMPLERS, loader['sampler'], ('dataset', ))
            done(f'{name}_dataloader.sampler')
    # the configs' own building blocks, outside the loaders
    if 'synthetic' in cfg:
        _check_signature(DATASETS, cfg['synthetic'])
        done('synthetic')
    for key in ('pipeline', 'model_pipeline'):
        for i, transform in enumerate(cfg.get(key) or []):
            TRANSFORMS.build(transform)
            done(f'{key}[{i}]')
    for key in ('val_evaluator', 'test_evaluator'):
        if cfg.get(key):
            metric = METRICS.build(cfg[key])
            assert type(metric).__name__ == cfg[key]['type']
            done(key)
    for name, hook in (cfg.get('default_hooks') or {}).items():
        assert type(HOOKS.build(hook)).__name__ == hook['type']
        done(f'default_hooks.{name}')
    for i, hook in enumerate(cfg.get('custom_hooks') or []):
        assert type(HOOKS.build(hook)).__name__ == hook['type']
        done(f'custom_hooks[{i}]')
    if cfg.get('log_processor'):
        LOG_PROCESSORS.build(cfg['log_processor'])
        done('log_processor')
    if cfg.get('label_set'):
        LABEL_GENERATORS.build(cfg['label_set']['generator'])
        done('label_set.generator')
    spec = cfg.get('self_training')
    if spec:
        nerf = MODELS.build(dict(spec['nerf'], instance_dims=16))
        assert type(nerf) is MODELS.get(spec['nerf']['type'])
        matcher = MATCHERS.build(spec['matcher'])
        assert type(matcher) is MATCHERS.get(spec['matcher']['type'])
        labeler = LABEL_GENERATORS.build(spec['labeler'])
        assert type(labeler) is LABEL_GENERATORS.get(spec['labeler']['type'])
        # unknown settings raise; the field's optimizer and schedule build
        settings = SelfTrainingSettings.from_config(spec)
        assert train_nerf(nerf, {}, {}, settings.nerf_train,
                          progress=False)['steps'] == 0
        done('self_training.nerf', 'self_training.matcher',
             'self_training.labeler')
    unchecked = [p for p in _type_paths(cfg) if not any(
        p == c or p.startswith(c + '.') or p.startswith(c + '[')
        for c in checked)]
    assert not unchecked, f'types in sections this test does not check: ' \
        f'{unchecked}'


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
    osp.join(CONFIGS, 'maprf', '*.py')) + glob.glob(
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
    assert cfg.train_cfg.max_epochs == hook.schedule.total_epochs
    spec = cfg.self_training
    assert MATCHERS.get(spec.matcher['type']) is not None
    assert LABEL_GENERATORS.get(spec.labeler['type']) is not None
    assert MODELS.get(spec.nerf['type']) is not None


@pytest.mark.parametrize('path', sorted(glob.glob(
    osp.join(CONFIGS, 'maprf', 'ablations', '*.py'))), ids=osp.basename)
def test_an_ablation_changes_one_field_of_its_base(path):
    base = _flat(Config.fromfile(osp.join(
        CONFIGS, 'maprf', 'maprf_mc_nerf.py')).self_training.to_dict())
    ablation = _flat(Config.fromfile(path).self_training.to_dict())
    changed = {k for k in base.keys() | ablation.keys()
               if base.get(k) != ablation.get(k)}
    sections = {k.split('.')[0] for k in changed}
    assert len(sections) == 1, changed  # one component, whole or a field


def test_the_main_job_is_the_mc_nerf_loop_with_the_multi_view_labeler():
    """configs/maprf_synthetic.py changes only the labeler of the loop it
    is based on: the same data, model, schedule, rounds and matcher."""
    main = _flat(Config.fromfile(osp.join(CONFIGS, 'maprf_synthetic.py'))
                 .to_dict())
    nerf = _flat(Config.fromfile(osp.join(
        CONFIGS, 'maprf', 'maprf_mc_nerf.py')).to_dict())
    changed = {k for k in main.keys() | nerf.keys()
               if main.get(k) != nerf.get(k)}
    assert changed and all(k.startswith('self_training.labeler.')
                           for k in changed), changed
    assert main['self_training.labeler.type'] == 'MultiViewLabeler'
