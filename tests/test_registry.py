import logging

import mmengine.registry as root
from mmengine.config import Config
from mmengine.logging import MMLogger
from mmengine.registry import DefaultScope

from projects.maprf import registry

ROOT_NAMES = [
    'RUNNERS', 'RUNNER_CONSTRUCTORS', 'LOOPS', 'HOOKS', 'STRATEGIES',
    'DATASETS', 'DATA_SAMPLERS', 'TRANSFORMS', 'MODELS', 'MODEL_WRAPPERS',
    'WEIGHT_INITIALIZERS', 'OPTIMIZERS', 'OPTIM_WRAPPERS',
    'OPTIM_WRAPPER_CONSTRUCTORS', 'PARAM_SCHEDULERS', 'METRICS', 'EVALUATOR',
    'TASK_UTILS', 'VISUALIZERS', 'VISBACKENDS', 'LOG_PROCESSORS',
    'INFERENCERS', 'FUNCTIONS'
]


def test_every_root_registry_has_a_maprf_child():
    for name in ROOT_NAMES:
        child = getattr(registry, name)
        assert child.scope == 'maprf', name
        assert child.parent is getattr(root, name), name
    assert registry.LABEL_GENERATORS.scope == 'maprf'
    assert registry.MATCHERS.scope == 'maprf'


class Records(logging.Handler):

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def test_build_from_config_without_scope_warnings(repo_root):
    records = Records()
    logger = MMLogger.get_instance('test_registry')
    logger.addHandler(records)
    cfg = Config.fromfile(f'{repo_root}/configs/toy/toy_cpu.py')
    DefaultScope.get_instance('test_registry', scope_name='maprf')
    with DefaultScope.overwrite_default_scope('maprf'):
        model = registry.MODELS.build(cfg.model)
        metric = registry.METRICS.build(
            dict(type='ChamferAPMetric', gt_file='unused.json'))
        hook = registry.HOOKS.build(dict(type='IterTimerHook'))  # mmengine's
    assert type(model).__name__ == 'ToyMapModel'
    assert type(metric).__name__ == 'ChamferAPMetric'
    assert type(hook).__name__ == 'IterTimerHook'
    logger.removeHandler(records)
    assert records.messages == []
