"""The GT firewall, proven: with the data root's whole gt/ folder moved
away and every GT producer and gt/ reader patched to raise (and log) in the
tools' processes (tests/tools/firewall/sitecustomize.py), the weak labels
are made by tools/make_labels.py and by the first use of the IPM config,
and the tiny map model trains on them. Validation reads the val GT, so the
training runs without validation."""
import os
import os.path as osp
import shutil
import subprocess
import sys

from projects.maprf.structures import load_map_json

FIREWALL = osp.join(osp.dirname(osp.abspath(__file__)), 'firewall')
WORLD = dict(terrain='hilly', rig='nuscenes', image_scale=0.03, frames=20,
             fps=10.0)


def _run(cwd, env, *args):
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    return proc.returncode, proc.stdout + proc.stderr


def test_weak_labels_and_training_never_touch_the_gt(repo_root, tmp_path):
    root = str(tmp_path / 'syn')
    code, out = _run(repo_root, dict(os.environ), 'tools/create_data.py',
                     'synthetic', '--out', root, '--scenes', '1',
                     '--val-scenes', '1', '--frames', '20',
                     '--image-scale', '0.03')
    assert code == 0, out
    away = str(tmp_path / 'gt_away')
    shutil.move(osp.join(root, 'gt'), away)  # the whole 3D map
    log = str(tmp_path / 'firewall.log')
    env = dict(os.environ, OMP_NUM_THREADS='1', MAPRF_FIREWALL_LOG=log,
               MAPRF_FIREWALL_GT=osp.join(root, 'gt'),
               PYTHONPATH=os.pathsep.join(
                   [FIREWALL, os.environ.get('PYTHONPATH', '')]))
    # the patches are in place: a GT producer raises
    code, out = _run(repo_root, env, '-c', 'from projects.maprf.'
                     'data_preparation.converters import frame_elements; '
                     'frame_elements([], None, None)')
    assert code != 0 and 'GT firewall: projects.maprf.data_preparation.' \
        'converters.world_element.frame_elements' in out
    # and so does any read of the GT folder, whatever the reader
    for reader in ("import pathlib; pathlib.Path('{}/train.json')"
                   '.read_text()', "import numpy; numpy.load('{}/x.npy')",
                   "import os; os.listdir('{}')",
                   "import cv2; cv2.imread('{}/x.png')"):
        code, out = _run(repo_root, env, '-c', reader.format(
            osp.join(root, 'gt')))
        assert code != 0 and 'GT firewall: ' in out, reader
    os.remove(log)

    labels = str(tmp_path / 'ipm.json')
    code, out = _run(repo_root, env, 'tools/make_labels.py', 'ipm', '--data',
                     root, '--out', labels, '--quiet')
    assert code == 0, out[-4000:]
    assert len(load_map_json(labels).samples) == 20
    work = str(tmp_path / 'work')
    options = [f'train_dataloader.dataset.data_root={root}',
               f'train_dataloader.dataset.label_file={root}/labels/ipm.json',
               'train_dataloader.dataset.scenes.train=1',
               'train_dataloader.dataset.scenes.val=1',
               'train_cfg.max_epochs=1', 'model.bev_encoder.bev_size=(10,20)',
               'val_dataloader=None', 'val_cfg=None', 'val_evaluator=None',
               'test_dataloader=None', 'test_cfg=None', 'test_evaluator=None']
    options += [f'train_dataloader.dataset.world.{k}={v}'
                for k, v in WORLD.items()]
    code, out = _run(repo_root, env, 'tools/train.py',
                     'configs/mapqr/mapqr_tiny_synthetic_ipm.py',
                     '--work-dir', work, '--cfg-options', *options)
    assert code == 0, out[-4000:]
    assert 'Making the label set' in out
    assert osp.isfile(osp.join(work, 'epoch_1.pth'))
    assert len(load_map_json(osp.join(root, 'labels', 'ipm.json')).samples
               ) == 20
    assert not osp.exists(log)  # nothing asked for the GT
    assert not osp.exists(osp.join(root, 'gt'))
