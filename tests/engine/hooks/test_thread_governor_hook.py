"""ThreadGovernorHook: built from the config's default hooks, it runs the
governor before every training, validation and test iteration."""
from unittest.mock import Mock

from mmengine.config import Config
from mmengine.registry import init_default_scope

from projects.maprf.engine.hooks.thread_governor_hook import runner_governor
from projects.maprf.registry import HOOKS


def test_default_runtime_builds_the_hook(repo_root):
    init_default_scope('maprf')
    cfg = Config.fromfile(f'{repo_root}/configs/_base_/default_runtime.py')
    hook = HOOKS.build(cfg.default_hooks.thread_governor)
    assert type(hook).__name__ == 'ThreadGovernorHook'
    assert hook.governor.interval == 1.0


def test_hook_steps_the_governor_before_every_iteration():
    init_default_scope('maprf')
    hook = HOOKS.build(dict(type='ThreadGovernorHook', interval=0.5))
    assert hook.governor.interval == 0.5
    hook.governor = Mock()
    runner = Mock()
    hook.before_train_iter(runner, 0)
    hook.before_val_iter(runner, 0, data_batch={})
    hook.before_test_iter(runner, 3)
    assert hook.governor.step.call_count == 3


def test_runner_governor_is_the_hooks():
    init_default_scope('maprf')
    hook = HOOKS.build(dict(type='ThreadGovernorHook'))
    runner = Mock(hooks=[Mock(), hook])
    assert runner_governor(runner) is hook.governor
    assert runner_governor(Mock(hooks=[Mock()])) is None
