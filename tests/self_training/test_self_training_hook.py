"""SelfTrainingHook's rounds and its checks of the run's config (the loop
itself runs in tests/tools/test_train_maprf.py)."""
import json
from types import SimpleNamespace

import pytest
from mmengine.config import Config

from projects.maprf.registry import HOOKS
from projects.maprf.self_training import SelfTrainingHook


def _runner(max_epochs, val_interval=1, label_file='labels.json',
            self_training=True):
    cfg = Config(dict(train_dataloader=dict(dataset=dict(
        label_file=label_file)), val_dataloader=dict()))
    if self_training:
        cfg.self_training = dict()
    return SimpleNamespace(cfg=cfg, max_epochs=max_epochs,
                           work_dir='work', train_loop=SimpleNamespace(
                               val_begin=1, val_interval=val_interval))


def test_rounds_of_epochs():
    hook = SelfTrainingHook(rounds=3, first_epochs=8, round_epochs=2)
    assert [hook.schedule.round_of(e) for e in (0, 7, 8, 9, 10, 13)] == [
        0, 0, 1, 1, 2, 3]
    assert [hook.schedule.last_epoch(r) for r in range(4)] == [8, 10, 12, 14]
    hook = SelfTrainingHook(rounds=1, first_epochs=3)
    assert hook.schedule.last_epoch(1) == 6


def test_config_checks():
    hook = HOOKS.build(dict(type='SelfTrainingHook', rounds=3,
                            first_epochs=8, round_epochs=2))
    hook.before_run(_runner(14, val_interval=2))
    assert hook.label_sets[0].endswith('labels.json')
    with pytest.raises(ValueError, match='max_epochs is 12.*need 14'):
        hook.before_run(_runner(12))
    with pytest.raises(ValueError, match='round 1 ends after epoch 10'):
        hook.before_run(_runner(14, val_interval=4))
    with pytest.raises(ValueError, match='label_file'):
        hook.before_run(_runner(14, label_file=None))
    with pytest.raises(ValueError, match='self_training section'):
        hook.before_run(_runner(14, self_training=False))
    with pytest.raises(ValueError, match='rounds >= 0'):
        SelfTrainingHook(rounds=-1)


def test_resumed_rounds_keep_their_label_sets_in_the_report(tmp_path):
    """A run resumed from a round's last checkpoint, which is saved before
    that round's validation completes its entry, still reports the label
    set of every round."""
    work = str(tmp_path)
    runner = _runner(4, label_file=str(tmp_path / 'ipm.json'))
    runner.work_dir, runner.cfg.resume, runner.epoch = work, True, 3
    hook = SelfTrainingHook(rounds=1, first_epochs=2, round_epochs=2)
    hook.before_run(runner)
    unreported = dict(label_set=None, val=None, label_quality=None,
                      seconds={'train': 1.0})
    round_1 = str(tmp_path / 'self_training' / 'round_1' / 'labels.json')
    hook.after_load_checkpoint(runner, dict(self_training=dict(
        round=1, label_sets={'0': str(tmp_path / 'ipm.json'), '1': round_1},
        entries={str(r): dict(unreported, round=r,
                              checkpoint=f'self_training/round_{r}/map.pth')
                 for r in (0, 1)})))
    runner.epoch = 4
    hook.before_val_epoch(runner)
    hook.after_val_epoch(runner, {})
    with open(tmp_path / 'self_training' / 'report.json') as f:
        rounds = json.load(f)['rounds']
    assert [r['label_set'] for r in rounds] == [
        'ipm.json', 'self_training/round_1/labels.json']
