"""The tiny MapQR configs as a user runs them, on a very small world:
weakly supervised training with the training GT deleted (the label set
made on first use), then test.py --out and the prediction picture."""
import os
import os.path as osp
import subprocess
import sys

from projects.maprf.structures import load_map_json

WORLD = dict(terrain='hilly', rig='nuscenes', image_scale=0.03, frames=20,
             fps=10.0)


def _run(repo_root, cwd, *args):
    env = dict(os.environ, OMP_NUM_THREADS='1')
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-4000:]
    return output


def _options(root):
    options = [f'val_evaluator.gt_file={root}/gt/val.json',
               f'test_evaluator.gt_file={root}/gt/val.json',
               f'train_dataloader.dataset.label_file={root}/labels/ipm.json',
               'train_cfg.max_epochs=1', 'train_cfg.val_interval=1',
               'model.bev_encoder.bev_size=(10,20)']
    for loader in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        options.append(f'{loader}.dataset.data_root={root}')
        options += [f'{loader}.dataset.world.{k}={v}'
                    for k, v in WORLD.items()]
        options += [f'{loader}.dataset.scenes.train=1',
                    f'{loader}.dataset.scenes.val=1']
    return options


def test_ipm_config_trains_without_the_training_gt(repo_root, tmp_path):
    root = str(tmp_path / 'syn')
    _run(repo_root, tmp_path, osp.join(repo_root, 'tools/create_data.py'),
         'synthetic', '--out', root, '--scenes', '1', '--val-scenes', '1',
         '--frames', '20', '--image-scale', '0.03')
    os.remove(osp.join(root, 'gt', 'train.json'))  # the firewall
    work = str(tmp_path / 'work')
    config = osp.join(repo_root, 'configs/mapqr/mapqr_tiny_synthetic_ipm.py')
    out = _run(repo_root, tmp_path, osp.join(repo_root, 'tools/train.py'),
               config, '--work-dir', work, '--cfg-options', *_options(root))
    assert 'Making the label set' in out
    labels = load_map_json(osp.join(root, 'labels', 'ipm.json'))
    assert len(labels.samples) == 20 and labels.meta['split'] == 'train'
    assert 'chamfer/3d/mAP' in out
    assert not osp.exists(osp.join(root, 'gt', 'train.json'))

    preds = str(tmp_path / 'preds.json')
    out = _run(repo_root, tmp_path, osp.join(repo_root, 'tools/test.py'),
               config, osp.join(work, 'epoch_1.pth'), '--work-dir', work,
               '--out', preds, '--cfg-options', *_options(root))
    predictions = load_map_json(preds)
    assert len(predictions.samples) == 20
    first = next(iter(predictions.samples.values()))
    assert first.to_elements(20).points.shape[-1] == 3

    picture = str(tmp_path / 'pred.png')
    _run(repo_root, tmp_path, osp.join(repo_root, 'tools/visualize.py'),
         root, '--split', 'val', '--pred', preds, '--out', picture)
    assert osp.getsize(picture) > 1000
