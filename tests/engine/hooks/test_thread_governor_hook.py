"""ThreadGovernorHook: built from the config's default hooks, it runs the
governor before every training, validation and test iteration: torch's
thread count follows a (simulated) competing process down and back up,
through the hook's iteration calls alone."""
from unittest.mock import Mock

import pytest
import torch
from mmengine.config import Config
from mmengine.registry import init_default_scope

from projects.maprf.engine import runner_governor
from projects.maprf.registry import HOOKS
from fake_machine import FakeMachine


def _hook(machine, **kwargs):
    init_default_scope('maprf')
    hook = HOOKS.build(dict(type='ThreadGovernorHook', **kwargs))
    hook.governor.stat = str(machine.stat)  # the fake machine's statistics
    return hook


def test_default_runtime_builds_the_hook(repo_root):
    init_default_scope('maprf')
    cfg = Config.fromfile(f'{repo_root}/configs/_base_/default_runtime.py')
    hook = HOOKS.build(cfg.default_hooks.thread_governor)
    assert type(hook).__name__ == 'ThreadGovernorHook'
    assert hook.governor.interval == 1.0
    assert hook.governor.max_threads == torch.get_num_threads()
    # before every other hook of an iteration (e.g. the timer's)
    assert hook.priority == 'VERY_HIGH'


def test_threads_follow_a_competing_process_through_the_iterations(
        tmp_path, monkeypatch):
    """Each kind of iteration measures (the runner calls them with
    keywords): the thread count drops to the core left while another
    process takes one, and all threads come back when it has gone."""
    machine = FakeMachine(tmp_path, monkeypatch)
    hook = _hook(machine, interval=0.5)
    assert hook.governor.interval == 0.5 and hook.governor.max_threads == 2
    runner = Mock()
    hook.before_train_iter(runner, batch_idx=0, data_batch=None)  # baseline
    machine.run(1.0, own_cores=2.0, other_cores=0.0)
    hook.before_train_iter(runner, batch_idx=1, data_batch=None)
    assert machine.threads == 2 and machine.calls == []  # alone
    machine.run(1.0, own_cores=1.1, other_cores=0.9)
    hook.before_train_iter(runner, batch_idx=2, data_batch=None)
    assert machine.threads == 1  # a competitor on one core
    machine.run(0.2, own_cores=1.0, other_cores=0.0)
    hook.before_val_iter(runner, batch_idx=0, data_batch={})
    assert machine.threads == 1  # within the interval: not measured
    machine.run(1.0, own_cores=1.0, other_cores=0.0)
    hook.before_val_iter(runner, batch_idx=1, data_batch={})
    assert machine.threads == 2  # gone: restored in validation
    machine.run(1.0, own_cores=1.0, other_cores=1.0)
    hook.before_test_iter(runner, batch_idx=0, data_batch={})
    assert machine.threads == 1  # back: followed in testing
    machine.run(1.0, own_cores=1.0, other_cores=0.0)
    hook.before_test_iter(runner, batch_idx=1, data_batch={})
    assert machine.threads == 2
    assert machine.calls == [1, 2, 1, 2]  # set only when it changes


@pytest.mark.parametrize('max_threads, busy_threads', [(1, 1), (2, 1)])
def test_the_hook_keeps_to_its_maximum(tmp_path, monkeypatch, max_threads,
                                       busy_threads):
    """``max_threads`` caps the count (torch started with 2) however idle
    the machine, and a saturated machine still leaves one thread."""
    machine = FakeMachine(tmp_path, monkeypatch, threads=2)
    hook = _hook(machine, max_threads=max_threads)
    assert hook.governor.max_threads == max_threads
    hook.before_train_iter(Mock(), batch_idx=0)
    machine.run(2.0, own_cores=0.5, other_cores=0.0)  # idle cores
    hook.before_train_iter(Mock(), batch_idx=1)
    assert machine.threads == max_threads
    machine.run(2.0, own_cores=0.5, other_cores=2.0)  # every core taken
    hook.before_train_iter(Mock(), batch_idx=2)
    assert machine.threads == busy_threads


def test_runner_governor_is_the_hooks():
    init_default_scope('maprf')
    hook = HOOKS.build(dict(type='ThreadGovernorHook'))
    runner = Mock(hooks=[Mock(), hook])
    assert runner_governor(runner) is hook.governor
    assert runner_governor(Mock(hooks=[Mock()])) is None
