"""tools/nerf_oracle.py: the GT elements as a round's predictions (offsets
and drops as asked), and a round from them whose untrained field gives
labels on the elements."""
import json
import os.path as osp
import subprocess
import sys

import numpy as np
import pytest

from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.evaluation import chamfer_ap
from projects.maprf.structures import load_map_json

sys.path.insert(0, osp.join(osp.dirname(__file__), '..', '..', 'tools'))
from nerf_oracle import gt_predictions  # noqa: E402

CONFIG = 'configs/mapqr/mapqr_tiny_synthetic_ipm.py'


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    root = str(tmp_path_factory.mktemp('oracle') / 'world')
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


def test_an_untrained_round_labels_the_elements(repo_root, world,
                                                tmp_path):
    root, _ = world
    out = str(tmp_path / 'oracle.json')
    options = [f'train_dataloader.dataset.data_root={root}',
               'train_dataloader.dataset.world.frames=20',
               'train_dataloader.dataset.scenes.train=1',
               'train_dataloader.dataset.scenes.val=1',
               'train_dataloader.dataset.label_file=None',
               'self_training.rays.labelled=64',
               'self_training.rays.background=64',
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
