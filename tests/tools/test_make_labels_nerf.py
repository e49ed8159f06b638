"""tools/make_labels.py nerf: one self-training round on a small world
whose gt/ folder is deleted (the weak-supervision firewall), its
provenance, progress bars, and resuming stage by stage."""
import json
import os
import os.path as osp
import subprocess
import sys

from projects.maprf.structures import load_map_json

CONFIG = 'configs/mapqr/mapqr_tiny_synthetic_ipm.py'


def run(repo_root, root, checkpoint, out, *extra, config=CONFIG):
    options = [
        f'train_dataloader.dataset.data_root={root}',
        'train_dataloader.dataset.world.frames=20',
        'train_dataloader.dataset.scenes.train=1',
        'train_dataloader.dataset.scenes.val=1',
        'self_training.rays.labelled=128',
        'self_training.rays.background=128',
        'self_training.nerf_train.batch_frames=4',
        'self_training.labeler.max_rays=256',
        f'train_dataloader.dataset.label_file={root}/labels/ipm.json',
    ]
    if config.endswith('maprf_no_nerf.py'):  # no field to configure
        options = [o for o in options if 'rays' not in o
                   and 'nerf_train' not in o]
    if '--matcher' not in extra:  # the default MapToRayMatcher's gates
        options += ['self_training.matcher.min_score=0.0',
                    'self_training.matcher.max_geometric_cost=100.0']
    return subprocess.run(
        [sys.executable, f'{repo_root}/tools/make_labels.py', 'nerf',
         '--config', f'{repo_root}/{config}', '--checkpoint', checkpoint,
         '--out', out, *extra, '--cfg-options', *options],
        capture_output=True, text=True, cwd=repo_root)


def report_of(proc):
    return json.loads(proc.stdout.splitlines()[-2])


def test_round_without_gt_and_resuming(repo_root, round_inputs, tmp_path):
    root, checkpoint = round_inputs
    out = str(tmp_path / 'labels' / 'nerf_round1.json')
    proc = run(repo_root, root, checkpoint, out)
    assert proc.returncode == 0, proc.stderr
    for bar in ('predict', 'match', 'training rays', 'train MC-NeRF',
                'NeRF pseudo labels'):
        assert bar in proc.stderr
    report = report_of(proc)
    assert set(report['stages']) == {'predict', 'match', 'rays', 'nerf',
                                     'label'}
    assert report['stages']['predict']['frames'] == 20
    assert report['stages']['match']['kept'] > 0
    assert report['stages']['nerf']['steps'] == 5  # 20 frames, 4 a step
    labels = load_map_json(out)
    assert len(labels.samples) == 20 and labels.dims == 3
    meta = labels.meta
    assert meta['label_set'] == 'nerf' and meta['round'] == 1
    assert meta['generator']['generator'] == 'NeRFLabeler'
    assert meta['generator']['matcher']['matcher'] == 'MapToRayMatcher'
    assert meta['generator']['map_checkpoint'] == checkpoint
    assert meta['generator']['rays']['aux_offsets'] == [-2.0, 2.0]
    assert meta['source']['generator'] == 'maprf-synthetic-2'
    stages = sorted(os.listdir(out + '.round'))
    assert {'predictions.json', 'predictions.features.npz', 'matches.json',
            'rays.npz', 'nerf.pth', 'report.json'} <= set(stages)

    # the same command again: every stage reused
    again = run(repo_root, root, checkpoint, out)
    assert again.returncode == 0, again.stderr
    assert report_of(again)['stages'] == {}
    reused = report_of(again)['reused']
    assert reused == report['stages']  # the reports they recorded then
    # another matcher: the predictions are reused, the rest is made again
    other = run(repo_root, root, checkpoint, out, '--matcher',
                'ConfidenceNMSMatcher', '--aux-offsets')
    assert other.returncode == 0, other.stderr
    assert set(report_of(other)['stages']) == {'match', 'rays', 'nerf',
                                               'label'}
    meta = load_map_json(out).meta['generator']
    assert meta['matcher']['matcher'] == 'ConfidenceNMSMatcher'
    assert meta['rays']['aux_offsets'] == []


def test_errors(repo_root, round_inputs, tmp_path):
    root, checkpoint = round_inputs
    proc = run(repo_root, root, str(tmp_path / 'missing.pth'),
               str(tmp_path / 'x.json'))
    assert proc.returncode != 0 and 'missing.pth' in proc.stderr
    # the hierarchical matcher needs the previous label set: asked for,
    # never taken from the config's training set; a missing one is named
    proc = run(repo_root, root, checkpoint, str(tmp_path / 'x.json'),
               '--matcher', 'HierarchicalMatcher')
    assert proc.returncode != 0
    assert 'give the round its previous_labels' in proc.stderr
    proc = run(repo_root, root, checkpoint, str(tmp_path / 'x.json'),
               '--matcher', 'HierarchicalMatcher', '--previous-labels',
               f'{root}/labels/ipm.json')
    assert proc.returncode != 0
    assert 'labels/ipm.json' in proc.stderr


def test_a_round_without_the_field(repo_root, round_inputs, tmp_path):
    """Self-training without the MC-NeRF (Table III): the kept predictions
    are the labels; no rays are drawn and no field is trained."""
    root, checkpoint = round_inputs
    out = str(tmp_path / 'predictions_round1.json')
    proc = run(repo_root, root, checkpoint, out,
               config='configs/maprf/ablations/maprf_no_nerf.py')
    assert proc.returncode == 0, proc.stderr
    report = report_of(proc)
    assert set(report['stages']) == {'predict', 'match', 'label'}
    assert 'train MC-NeRF' not in proc.stderr
    labels = load_map_json(out)
    assert labels.meta['label_set'] == 'predictions'
    assert labels.meta['generator']['generator'] == 'PredictionLabeler'
    assert sum(len(s.labels) for s in labels.samples.values()) == \
        report['stages']['match']['kept'] == report['stages']['label']['kept']
    assert not osp.exists(osp.join(out + '.round', 'nerf.pth'))
