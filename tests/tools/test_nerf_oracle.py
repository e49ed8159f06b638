"""tools/nerf_oracle.py (projects/maprf/analysis/oracle_round.py): the GT
elements as a round's predictions (offsets, noise, drops and false
elements as asked), a round from them whose
untrained field gives labels on the elements, and a multi-view round that
moves offset conditions nearer the truth, its conditions written beside
it."""
import json
import os.path as osp
import subprocess
import sys

import numpy as np
import pytest

from projects.maprf.analysis import gt_predictions
from projects.maprf.data_preparation import prepare_synthetic
from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.evaluation import chamfer_ap, element_distances
from projects.maprf.structures import load_map_json

CONFIG = 'configs/mapqr/mapqr_tiny_synthetic_ipm.py'


def _world_options(root):
    """--cfg-options for the round on the module's world."""
    return [f'train_dataloader.dataset.data_root={root}',
            'train_dataloader.dataset.world.frames=20',
            'train_dataloader.dataset.scenes.train=1',
            'train_dataloader.dataset.scenes.val=1',
            'train_dataloader.dataset.label_file=None']


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    root = str(tmp_path_factory.mktemp('oracle') / 'world')
    prepare_synthetic(dict(data_root=root, world=dict(frames=20),
                           scenes=dict(train=1, val=1)))
    dataset = SyntheticMapDataset(root, 'train', dict(frames=20),
                                  dict(train=1, val=1), load_images=False)
    return root, dataset


def test_gt_predictions_offsets_and_drops(world):
    root, dataset = world
    gt = load_map_json(osp.join(root, 'gt', 'train.json'))
    exact = gt_predictions(gt, dataset.data_list, 20)
    first = gt.samples[exact[0].token].to_elements(20)
    np.testing.assert_allclose(exact[0].elements.points, first.points)
    assert (exact[0].elements.scores == 1).all()
    assert exact[0].instance_features.shape == (len(first), 32)
    moved = gt_predictions(gt, dataset.data_list, 20, offset_z=0.5)
    shift = moved[0].elements.points - first.points
    assert np.abs(shift[..., :2]).max() == 0
    assert np.ptp(shift[..., 2], axis=1).max() < 1e-6  # one per element
    assert np.abs(shift[..., 2]).max() > 0.05
    none = gt_predictions(gt, dataset.data_list, 20, drop=1.0)
    assert all(len(p.elements) == 0 for p in none)
    noisy = gt_predictions(gt, dataset.data_list, 20, noise=0.2)
    shift = noisy[0].elements.points - first.points
    assert 0.15 < shift.std() < 0.25
    assert np.ptp(shift[..., 2], axis=1).min() > 0


def test_gt_predictions_add_false_elements_away_from_the_true(world):
    root, dataset = world
    gt = load_map_json(osp.join(root, 'gt', 'train.json'))
    exact = gt_predictions(gt, dataset.data_list, 20)
    extra = gt_predictions(gt, dataset.data_list, 20, spurious=0.5)
    true_count = sum(len(p.elements) for p in exact)
    false_count = sum(len(p.elements) for p in extra) - true_count
    assert 0.3 * true_count < false_count < 0.7 * true_count
    for real, more in zip(exact, extra):
        n = len(real.elements)
        np.testing.assert_allclose(more.elements.points[:n],
                                   real.elements.points)
        for false, label in zip(more.elements.points[n:],
                                more.elements.labels[n:]):
            # a copy of one of the frame's elements, moved 3-10 m in x-y
            same = real.elements.points[real.elements.labels == label]
            moved = np.linalg.norm((false - same)[..., :2], axis=-1)
            assert np.ptp(moved, axis=1).min() < 1e-6
            assert 3 - 1e-6 <= moved[:, 0].min() <= 10 + 1e-6


def test_an_untrained_round_labels_the_elements(repo_root, world,
                                                tmp_path):
    root, _ = world
    out = str(tmp_path / 'oracle.json')
    options = _world_options(root) + [
        'self_training.rays.labelled=64', 'self_training.rays.background=64',
        'self_training.nerf_train.epochs=0.001',
        'self_training.labeler.max_rays=512']
    proc = subprocess.run(
        [sys.executable, 'tools/nerf_oracle.py', '--config', CONFIG,
         '--out', out, '--quiet', '--cfg-options', *options],
        capture_output=True, text=True, cwd=repo_root)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.splitlines()[-2])
    assert report['stages']['predict']['frames'] == 20
    settings = json.load(open(out + '.round/predict.stage.json'))
    assert 'oracle' in json.dumps(settings)
    gt = load_map_json(osp.join(root, 'gt', 'train.json'))
    labels = load_map_json(out)
    assert set(labels.samples) == set(gt.samples)
    result = chamfer_ap(labels.samples, gt.samples, gt.classes, dims=3)
    assert result.mAP > 0.3, result.class_AP
    # an oracle set says so, and weak training refuses it
    assert labels.meta['oracle']['offset_xy'] == 0.0
    with pytest.raises(ValueError, match='made from the 3D GT'):
        SyntheticMapDataset(root, 'train', dict(frames=20),
                            dict(train=1, val=1), label_file=out)


def test_a_multi_view_round_moves_offset_conditions_nearer(
        repo_root, world, tmp_path):
    """The moves alone (the compare with the previous labels, the world's
    IPM labels, off: on this one-scene world it gives boundaries their IPM
    labels, which are farther off than these conditions)."""
    root, _ = world
    out, conditions = str(tmp_path / 'mv.json'), str(tmp_path / 'cond.json')
    ipm = str(tmp_path / 'ipm.json')
    options = _world_options(root) + [
        'self_training.labeler.compare_previous=False']
    proc = subprocess.run(
        [sys.executable, 'tools/make_labels.py', 'ipm', '--data', root,
         '--split', 'train', '--out', ipm, '--quiet'],
        capture_output=True, text=True, cwd=repo_root)
    assert proc.returncode == 0, proc.stderr
    args = ['--config', CONFIG, '--out', out, '--quiet', '--offset-xy',
            '1.0', '--offset-z', '0.5', '--self-training',
            'configs/_base_/self_training/multi_view_cpu.py',
            '--conditions-out', conditions]
    # the labeler reads the previous round's labels: none given, an error
    proc = subprocess.run(
        [sys.executable, 'tools/nerf_oracle.py', *args, '--cfg-options',
         *options], capture_output=True, text=True, cwd=repo_root)
    assert proc.returncode != 0
    assert 'MultiViewLabeler labels from the previous' in proc.stderr
    proc = subprocess.run(
        [sys.executable, 'tools/nerf_oracle.py', *args, '--previous-labels',
         ipm, '--cfg-options', *options],
        capture_output=True, text=True, cwd=repo_root)
    assert proc.returncode == 0, proc.stderr
    gt = load_map_json(osp.join(root, 'gt', 'train.json'))
    given = load_map_json(conditions)
    assert given.meta['label_set'] == 'oracle_conditions'
    assert given.meta['oracle']['offset_xy'] == 1.0
    labels = load_map_json(out)
    assert labels.meta['generator']['generator'] == 'MultiViewLabeler'
    assert labels.meta['generator']['previous_labels'] == ipm
    before = element_distances(given.samples, gt.samples, dims=3)
    after = element_distances(labels.samples, gt.samples, dims=3)
    for name in ('divider', 'boundary'):
        assert np.median(after.to_gt[name]) < 0.6 * np.median(
            before.to_gt[name]), name
