"""The toy config end to end, as a user runs it: train, resume, test with
--out, and a 2-process run under torchrun (gloo on CPU)."""
import glob
import os
import os.path as osp
import re
import socket
import subprocess
import sys

from projects.maprf.structures import load_map_json

CONFIG = 'configs/toy/toy_cpu.py'


def run(repo_root, cwd, *args, timeout=300):
    env = dict(os.environ, PYTHON=sys.executable, OMP_NUM_THREADS='1')
    proc = subprocess.run(
        list(args),
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-4000:]
    return output


def val_maps(output):
    return [float(m) for m in re.findall(r'chamfer/bev/mAP: ([0-9.]+)',
                                         output)]


def test_train_resume_and_test(repo_root, tmp_path):
    config = osp.join(repo_root, CONFIG)
    work = str(tmp_path / 'work')
    out = run(repo_root, tmp_path, sys.executable,
              osp.join(repo_root, 'tools/train.py'), config, '--work-dir',
              work)
    assert osp.exists(osp.join(work, 'epoch_2.pth'))
    first = val_maps(out)
    assert len(first) == 2 and first[1] > first[0]  # it learns
    assert 'Failed to search registry' not in out
    assert 'Failed to import' not in out
    assert osp.exists(tmp_path / 'data/toy/gt/val.json')

    out = run(repo_root, tmp_path, sys.executable,
              osp.join(repo_root, 'tools/train.py'), config, '--work-dir',
              work, '--resume', '--cfg-options', 'train_cfg.max_epochs=3')
    assert 'resumed epoch: 2' in out
    assert len(val_maps(out)) == 1  # only epoch 3 ran
    assert osp.exists(osp.join(work, 'epoch_3.pth'))

    preds = str(tmp_path / 'preds.json')
    out = run(repo_root, tmp_path, sys.executable,
              osp.join(repo_root, 'tools/test.py'), config,
              osp.join(work, 'epoch_3.pth'), '--work-dir', work, '--out',
              preds)
    assert 'chamfer/3d/mAP' in out
    assert len(load_map_json(preds).samples) == 64


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def test_two_process_cpu_training_and_resume(repo_root, tmp_path):
    work = str(tmp_path / 'work')
    env_args = ['env', f'PORT={free_port()}']
    out = run(repo_root, tmp_path, *env_args, 'bash',
              osp.join(repo_root, 'tools/dist_train.sh'),
              osp.join(repo_root, CONFIG), '2', '--work-dir', work)
    assert 'Distributed training: True' in out
    assert len(val_maps(out)) == 2
    assert osp.exists(tmp_path / 'data/toy/gt/val.json')  # cwd-relative
    assert osp.exists(osp.join(work, 'epoch_2.pth'))
    out = run(repo_root, tmp_path, *env_args, 'bash',
              osp.join(repo_root, 'tools/dist_train.sh'),
              osp.join(repo_root, CONFIG), '2', '--work-dir', work,
              '--resume', '--cfg-options', 'train_cfg.max_epochs=3')
    assert 'resumed epoch: 2' in out
    assert len(glob.glob(osp.join(work, 'epoch_*.pth'))) == 3
