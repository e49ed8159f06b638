"""tools/train.py on the whole self-training loop (SelfTrainingHook) with
the MC-NeRF (configs/maprf/maprf_mc_nerf.py) on a small world with every
GT file moved away and the GT firewall in place; its report; runs killed
inside the prediction, NeRF-training and labelling stages that, resumed,
end with the same label set as the uninterrupted run; the loop under
tools/dist_train.sh with 2 CPU processes, whose round gives the label set
one process makes from the same round-0 model; and the README's main job
(configs/maprf_synthetic.py, the multi-view labeler) behind the same
firewall."""
import json
import os
import os.path as osp
import shutil
import socket
import subprocess
import sys

import numpy as np
import pytest

from projects.maprf.structures import load_map_json

HERE = osp.dirname(osp.abspath(__file__))
CONFIG = 'configs/maprf/maprf_mc_nerf.py'
MAIN_JOB = 'configs/maprf_synthetic.py'
WORLD = dict(terrain='hilly', rig='nuscenes', image_scale=0.03, frames=20,
             fps=10.0)


def _options(root):
    options = [
        f'train_dataloader.dataset.data_root={root}',
        f'train_dataloader.dataset.label_file={root}/labels/ipm.json',
        'train_dataloader.dataset.scenes.train=2',
        'train_dataloader.dataset.scenes.val=1',
        'model.bev_encoder.bev_size=(10,20)',
        'custom_hooks.0.rounds=1', 'custom_hooks.0.first_epochs=1',
        'custom_hooks.0.round_epochs=1', 'train_cfg.max_epochs=2',
        'default_hooks.checkpoint.interval=1',
        'self_training.rays.labelled=64', 'self_training.rays.background=64',
        'self_training.nerf_train.batch_frames=4',
        'self_training.labeler.max_rays=128',
        # the untrained model's predictions pass the matcher's gates
        'self_training.matcher.min_score=0.0',
        'self_training.matcher.max_geometric_cost=100.0',
        # two scene workers share the world, the match and label stages
        # (one process; under torchrun the ranks share them instead)
        'scene_workers=2',
        # validation reads the val GT, which is moved away too
        'val_dataloader=None', 'val_cfg=None', 'val_evaluator=None',
        'test_dataloader=None', 'test_cfg=None', 'test_evaluator=None']
    return options + [f'train_dataloader.dataset.world.{k}={v}'
                      for k, v in WORLD.items()]


def _train(repo_root, root, work, env_dir=None, extra_env=None, *args):
    env = dict(os.environ, OMP_NUM_THREADS='1', **(extra_env or {}))
    if env_dir:
        env['PYTHONPATH'] = os.pathsep.join(
            [osp.join(HERE, env_dir), os.environ.get('PYTHONPATH', '')])
    proc = subprocess.run(
        [sys.executable, 'tools/train.py', CONFIG, '--work-dir', work, *args,
         '--cfg-options', *_options(root)], cwd=repo_root, env=env,
        capture_output=True, text=True, timeout=600)
    return proc.returncode, proc.stdout + proc.stderr


@pytest.fixture(scope='module')
def loop(tmp_path_factory, repo_root):
    """A two-scene world without its gt/ folder, and the uninterrupted
    loop (round 0 and one self-training round) run behind the GT
    firewall."""
    base = tmp_path_factory.mktemp('maprf_loop')
    root = str(base / 'world')
    proc = subprocess.run(
        [sys.executable, 'tools/create_data.py', 'synthetic', '--out', root,
         '--scenes', '2', '--val-scenes', '1', '--frames', '20',
         '--image-scale', '0.03'], cwd=repo_root, capture_output=True,
        text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    shutil.move(osp.join(root, 'gt'), str(base / 'gt_away'))
    log = str(base / 'firewall.log')
    work = str(base / 'work')
    code, out = _train(repo_root, root, work, 'firewall', dict(
        MAPRF_FIREWALL_LOG=log, MAPRF_FIREWALL_GT=osp.join(root, 'gt')))
    assert code == 0, out[-4000:]
    assert not osp.exists(log)  # nothing asked for the GT
    return root, work, out


def _elements(path):
    return {t: (s.labels, s.polylines) for t, s in
            load_map_json(path).samples.items()}


def _same_labels(a, b):
    first, second = _elements(a), _elements(b)
    assert first.keys() == second.keys()
    for token, (labels, lines) in first.items():
        other_labels, other_lines = second[token]
        assert list(labels) == list(other_labels), token
        for line, other in zip(lines, other_lines):
            np.testing.assert_allclose(line, other, atol=1e-4)


def test_the_loop_and_its_report(loop):
    root, work, out = loop
    assert 'self-training: round 1 of 1' in out
    assert f'training on {work}/self_training/round_1/labels.json' in out
    folder = osp.join(work, 'self_training')
    with open(osp.join(folder, 'report.json')) as f:
        rounds = json.load(f)['rounds']
    assert [r['round'] for r in rounds] == [0, 1]
    assert rounds[0]['label_set'] == osp.relpath(
        osp.join(root, 'labels', 'ipm.json'), work)
    assert rounds[1]['label_set'] == 'self_training/round_1/labels.json'
    for entry in rounds:
        assert osp.isfile(osp.join(work, entry['checkpoint']))
        assert entry['val'] is None and entry['label_quality'] is None
        assert entry['seconds']['train'] > 0
    assert {'predict', 'match', 'rays', 'nerf', 'label'} <= set(
        rounds[1]['seconds'])
    labels = load_map_json(osp.join(work, rounds[1]['label_set']))
    assert labels.meta['label_set'] == 'nerf' and labels.meta['round'] == 1
    assert labels.meta['generator']['map_checkpoint'] == osp.join(
        work, rounds[0]['checkpoint'])
    assert len(labels.samples) == 40
    with open(osp.join(folder, 'report.md')) as f:
        table = f.read()
    assert '| 1 |' in table and 'predict' in table
    for png in ('curves.png', 'round_1/sample.png'):
        with open(osp.join(folder, png), 'rb') as f:
            assert f.read(8) == b'\x89PNG\r\n\x1a\n'
    assert "round 1's labels of" in out


def test_the_main_job_behind_the_firewall(repo_root, loop, tmp_path):
    """The README's main job: round 0 on the IPM labels, then a round whose
    labels are the multi-view labeler's, from the IPM labels' instances,
    with no field trained and no GT read."""
    root, _, _ = loop
    work = str(tmp_path / 'work')
    log = str(tmp_path / 'firewall.log')
    options = [o for o in _options(root)
               if not o.startswith('self_training.labeler.')]
    proc = subprocess.run(
        [sys.executable, 'tools/train.py', MAIN_JOB, '--work-dir', work,
         '--cfg-options', *options], cwd=repo_root,
        env=dict(os.environ, OMP_NUM_THREADS='1', **_firewall(root, log)),
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    assert not osp.exists(log)  # nothing asked for the GT
    assert osp.isfile(log + '.installed')
    with open(osp.join(work, 'self_training', 'report.json')) as f:
        rounds = json.load(f)['rounds']
    assert [r['round'] for r in rounds] == [0, 1]
    assert {'predict', 'match', 'label'} <= set(rounds[1]['seconds'])
    assert not {'rays', 'nerf'} & set(rounds[1]['seconds'])
    labels = load_map_json(osp.join(work, rounds[1]['label_set']))
    assert labels.meta['label_set'] == 'multi_view'
    assert labels.meta['generator']['previous_labels'] == osp.join(
        root, 'labels', 'ipm.json')
    assert len(labels.samples) == 40
    assert all(s.instances is not None for s in labels.samples.values()
               if len(s.labels))


@pytest.mark.parametrize('stage', ['predict', 'nerf', 'label'])
def test_killed_in_a_stage_and_resumed(repo_root, loop, tmp_path, stage):
    root, uninterrupted, _ = loop
    work = str(tmp_path / 'work')
    code, out = _train(repo_root, root, work, 'kill_points',
                       dict(MAPRF_KILL_AT=stage))
    assert code == -9, out[-4000:]
    labels = osp.join(work, 'self_training', 'round_1', 'labels.json')
    assert not osp.exists(labels)
    code, out = _train(repo_root, root, work, None, None, '--resume')
    assert code == 0, out[-4000:]
    assert 'Epoch(train) [1]' not in out  # round 0 was not trained again
    if stage != 'predict':  # finished stages are reused
        assert 'predict:' not in out
    if stage == 'label':
        assert 'train MC-NeRF' not in out
    # the stages finished before the kill keep their times in the report
    with open(osp.join(work, 'self_training', 'report.json')) as f:
        seconds = json.load(f)['rounds'][1]['seconds']
    assert {'predict', 'match', 'rays', 'nerf', 'label', 'train'} <= set(
        seconds)
    _same_labels(labels, osp.join(uninterrupted, 'self_training',
                                  'round_1', 'labels.json'))


def _firewall(root, log):
    """The environment of a process behind the GT firewall."""
    return dict(MAPRF_FIREWALL_LOG=log, MAPRF_FIREWALL_GT=osp.join(root, 'gt'),
                PYTHONPATH=os.pathsep.join([osp.join(HERE, 'firewall'),
                                            os.environ.get('PYTHONPATH', '')]))


def test_two_processes(repo_root, loop, tmp_path):
    """Both processes of the run (and the launcher) behind the GT
    firewall."""
    root, _, _ = loop
    work = str(tmp_path / 'work')
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    log = str(tmp_path / 'firewall.log')
    env = dict(os.environ, OMP_NUM_THREADS='1', PYTHON=sys.executable,
               PORT=str(port), **_firewall(root, log))
    proc = subprocess.run(
        ['bash', 'tools/dist_train.sh', CONFIG, '2', '--work-dir', work,
         '--cfg-options', *_options(root)], cwd=repo_root, env=env,
        capture_output=True, text=True, timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert 'Distributed training: True' in out
    assert not osp.exists(log)  # nothing asked for the GT
    with open(log + '.installed') as f:
        ranks = {line.split()[1] for line in f}
    assert {'0', '1'} <= ranks  # both ranks (and the launcher, '-')
    labels = osp.join(work, 'self_training', 'round_1', 'labels.json')
    assert len(load_map_json(labels).samples) == 40
    # one process, the same round-0 model: the same round outputs
    single = str(tmp_path / 'single.json')
    options = [o for o in _options(root) if not o.startswith(
        ('custom_hooks', 'train_cfg', 'default_hooks', 'val', 'test'))]
    proc = subprocess.run(
        [sys.executable, 'tools/make_labels.py', 'nerf', '--config', CONFIG,
         '--checkpoint', osp.join(work, 'self_training', 'round_0',
                                  'map.pth'), '--out', single, '--quiet',
         '--cfg-options', *options], cwd=repo_root, env=env,
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    _same_labels(labels, single)


@pytest.mark.parametrize('variant', [
    # the hierarchical matcher against the previous (IPM) label set, and
    # the labeler's IPM fallback
    (CONFIG, 'self_training.matcher.max_geometric_cost', '--matcher',
     'HierarchicalMatcher', '--previous-labels', 'IPM', '--cfg-options',
     'self_training.labeler.fallback=ipm',
     'self_training.matcher.max_points_cost=100.0'),
    # the predictions as labels (no field)
    ('configs/maprf/ablations/maprf_no_nerf.py', 'self_training.labeler.',
     '--cfg-options'),
    # the multi-view labeler with its previous (IPM) labels as anchors,
    # compare and fallback
    (MAIN_JOB, 'self_training.labeler.',
     '--previous-labels', 'IPM', '--cfg-options')],
    ids=['hierarchical-ipm-fallback', 'prediction-labels', 'multi-view'])
def test_other_rounds_behind_the_firewall(repo_root, loop, tmp_path,
                                          variant):
    """The round's other matchers and labelers, from the loop's round-0
    model, read no GT (``variant``: the config, the loop's options it
    does not take, the tool's arguments)."""
    root, work, _ = loop
    config, unused, *args = variant
    args = [f'{root}/labels/ipm.json' if a == 'IPM' else a for a in args]
    options = [o for o in _options(root) if not o.startswith(
        ('custom_hooks', 'train_cfg', 'default_hooks', 'val', 'test',
         unused))]
    log = str(tmp_path / 'firewall.log')
    out = str(tmp_path / 'labels.json')
    proc = subprocess.run(
        [sys.executable, 'tools/make_labels.py', 'nerf', '--config', config,
         '--checkpoint', osp.join(work, 'self_training', 'round_0',
                                  'map.pth'), '--out', out, '--quiet',
         *args, *options], cwd=repo_root,
        env=dict(os.environ, OMP_NUM_THREADS='1', **_firewall(root, log)),
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert len(load_map_json(out).samples) == 40
    assert not osp.exists(log)
    assert osp.isfile(log + '.installed')
