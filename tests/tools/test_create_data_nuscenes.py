"""tools/create_data.py nuscenes on the real scene-0061 keyframe (no
images)."""
import json
import os.path as osp
import subprocess
import sys

import pytest
from nuscenes_layout import linked_copy

pytest.importorskip('nuscenes')


def tool(repo_root, *args):
    return subprocess.run(
        [sys.executable, f'{repo_root}/tools/create_data.py', 'nuscenes',
         *args], capture_output=True, text=True)


def test_convert_without_images(repo_root, nuscenes_root, tmp_path):
    out = str(tmp_path / 'out')
    args = ['--root', nuscenes_root['root'], '--version', 'v1.0-mini',
            '--out', out, '--no-images', '--image-scale', '0.05',
            '--split', 'train', '--lidar-sweeps', '1',
            '--pc-range', '-20', '-10', '-5', '20', '10', '3']
    proc = tool(repo_root, *args)
    assert proc.returncode == 0, proc.stderr
    assert 'train scenes' in proc.stderr  # the progress bar
    assert ('train: 1 scenes, 1 frames (7 listed scenes not in v1.0-mini)'
            in proc.stdout)
    assert 'vertex heights: lidar' in proc.stdout
    with open(osp.join(out, 'gt', 'train.json')) as f:
        samples = json.load(f)['samples']
    assert [s['token'] for s in samples] == ['scene-0061/000']
    for element in samples[0]['elements']:
        for x, y, _ in element['points']:
            assert abs(x) <= 20 + 1e-6 and abs(y) <= 10 + 1e-6
    assert not osp.exists(osp.join(out, 'train', 'scene-0061', '000',
                                   'CAM_FRONT.jpg'))
    proc = tool(repo_root, *args)  # finished: nothing to redo
    assert proc.returncode == 0 and 'train scenes: 0scene' in proc.stderr


def test_errors_are_reported(repo_root, nuscenes_root, tmp_path):
    proc = tool(repo_root, '--root', str(tmp_path / 'none'), '--out',
                str(tmp_path / 'out'), '--version', 'v1.0-mini')
    assert proc.returncode != 0 and 'root not found' in proc.stderr
    expansion = osp.join('maps', 'expansion', 'singapore-onenorth.json')
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root',
                       [expansion])
    proc = tool(repo_root, '--root', root, '--out', str(tmp_path / 'out'),
                '--version', 'v1.0-mini', '--no-images')
    assert proc.returncode != 0
    assert osp.join(root, expansion) in proc.stderr
    assert not osp.exists(tmp_path / 'out' / 'meta.json')
