"""The tiny MapQR configs as a user runs them, on a very small world:
weakly supervised training with the training GT out of the data root (the
label set made on first use) that learns, then test.py --out and the
prediction picture."""
import os
import os.path as osp
import shutil
import subprocess
import sys

import torch
from mmengine.config import Config

from projects.maprf.evaluation import chamfer_ap
from projects.maprf.registry import MODELS
from projects.maprf.structures import load_map_json

WORLD = dict(terrain='hilly', rig='nuscenes', image_scale=0.03, frames=20,
             fps=10.0)
BEV_SIZE = (10, 20)
EPOCHS = 20  # 100 iterations of batch 4
CONFIG = 'configs/mapqr/mapqr_tiny_synthetic_ipm.py'


def _run(repo_root, cwd, *args):
    env = dict(os.environ, OMP_NUM_THREADS='1')
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-4000:]
    return output


def _options(root):
    """A short schedule (lr 2e-3, 10 warmup iterations; validation on the
    val scene and a checkpoint after the last epoch only) on the small
    world; tests on the training scene."""
    options = [f'val_evaluator.gt_file={root}/gt/val.json',
               f'test_evaluator.gt_file={root}/gt/train.json',
               'test_dataloader.dataset.split=train',
               f'train_dataloader.dataset.label_file={root}/labels/ipm.json',
               f'train_cfg.max_epochs={EPOCHS}',
               f'train_cfg.val_interval={EPOCHS}',
               f'default_hooks.checkpoint.interval={EPOCHS}',
               'optim_wrapper.optimizer.lr=2e-3', 'param_scheduler.0.end=10',
               f'model.bev_encoder.bev_size={BEV_SIZE}'.replace(' ', '')]
    for loader in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        options.append(f'{loader}.dataset.data_root={root}')
        options += [f'{loader}.dataset.world.{k}={v}'
                    for k, v in WORLD.items()]
        options += [f'{loader}.dataset.scenes.train=1',
                    f'{loader}.dataset.scenes.val=1']
    return options


def _untrained_checkpoint(config, path):
    """Saves the config's model as built (random initialisation, torch seed
    0) as a checkpoint ``path`` for tools/test.py."""
    cfg = Config.fromfile(config).model
    cfg.bev_encoder.bev_size = BEV_SIZE
    torch.manual_seed(0)
    torch.save(dict(state_dict=MODELS.build(cfg).state_dict()), path)


def _test_map(repo_root, cwd, checkpoint, options, out, gt_file):
    """3D mAP of tools/test.py's predictions (``--out``) on the training
    scene against its GT file."""
    _run(repo_root, cwd, osp.join(repo_root, 'tools/test.py'),
         osp.join(repo_root, CONFIG), checkpoint, '--work-dir',
         str(cwd / 'test'), '--out', out, '--cfg-options', *options)
    predictions = load_map_json(out).samples
    gt = load_map_json(gt_file).samples
    assert list(predictions) == list(gt)
    return chamfer_ap(predictions, gt, dims=3).mAP


def test_ipm_config_learns_without_the_training_gt(repo_root, tmp_path):
    """Trained on its elevation-IPM labels of one 20-frame scene, with the
    training split's GT file moved out of the data root for the whole run,
    the model is evaluated on that training scene (it overfits a tiny
    world; the GT is put back only for this). Measured 3D mAP after 20
    epochs with training seeds 0, 1 and 2: 0.262, 0.491, 0.317; the
    untrained model: 0.000; the labels themselves: 0.425."""
    root = str(tmp_path / 'syn')
    _run(repo_root, tmp_path, osp.join(repo_root, 'tools/create_data.py'),
         'synthetic', '--out', root, '--scenes', '1', '--val-scenes', '1',
         '--frames', '20', '--image-scale', '0.03')
    gt_train = osp.join(root, 'gt', 'train.json')
    held_out = str(tmp_path / 'held_out_gt_train.json')
    shutil.move(gt_train, held_out)  # the firewall
    work = str(tmp_path / 'work')
    config = osp.join(repo_root, CONFIG)
    options = _options(root)
    out = _run(repo_root, tmp_path, osp.join(repo_root, 'tools/train.py'),
               config, '--work-dir', work, '--cfg-options', *options)
    assert 'Making the label set' in out
    labels = load_map_json(osp.join(root, 'labels', 'ipm.json'))
    assert len(labels.samples) == 20 and labels.meta['split'] == 'train'
    assert 'chamfer/3d/mAP' in out  # validated on the val scene
    assert not osp.exists(gt_train)
    shutil.move(held_out, gt_train)

    preds = str(tmp_path / 'preds.json')
    trained = _test_map(repo_root, tmp_path,
                        osp.join(work, f'epoch_{EPOCHS}.pth'), options,
                        preds, gt_train)
    untrained_checkpoint = str(tmp_path / 'untrained.pth')
    _untrained_checkpoint(config, untrained_checkpoint)
    untrained = _test_map(repo_root, tmp_path, untrained_checkpoint, options,
                          str(tmp_path / 'untrained.json'), gt_train)
    assert trained > 0.15 and trained > untrained + 0.15, (trained,
                                                           untrained)
    first = next(iter(load_map_json(preds).samples.values()))
    assert first.to_elements(20).points.shape[-1] == 3

    picture = str(tmp_path / 'pred.png')
    _run(repo_root, tmp_path, osp.join(repo_root, 'tools/visualize.py'),
         root, '--split', 'train', '--pred', preds, '--out', picture)
    assert osp.getsize(picture) > 1000
