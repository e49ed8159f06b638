"""tools/create_data.py av2 on the real AV2 fixture log (no images)."""
import json
import os
import os.path as osp
import subprocess
import sys

import pytest

LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'


def _fixture_log(repo_root):
    return osp.join(repo_root, 'tests', 'data', 'av2', LOG_ID)


def tool(repo_root, *args):
    return subprocess.run(
        [sys.executable, f'{repo_root}/tools/create_data.py', 'av2', *args],
        capture_output=True, text=True)


def test_convert_without_images(repo_root, tmp_path):
    pytest.importorskip('av2')
    root = tmp_path / 'root'
    os.makedirs(root / 'val')
    os.symlink(_fixture_log(repo_root), root / 'val' / LOG_ID)
    out = str(tmp_path / 'out')
    args = ['--root', str(root), '--out', out, '--no-images',
            '--image-scale', '0.05', '--frames-from', 'poses',
            '--frame-stride', '20', '--max-frames', '4', '--split', 'val',
            '--pc-range', '-20', '-10', '-5', '20', '10', '3']
    proc = tool(repo_root, *args)
    assert proc.returncode == 0, proc.stderr
    assert 'val logs' in proc.stderr  # the progress bar
    assert 'val: 1 logs, 4 frames' in proc.stdout
    with open(osp.join(out, 'gt', 'val.json')) as f:
        samples = json.load(f)['samples']
    assert len(samples) == 4
    for sample in samples:
        for element in sample['elements']:
            for x, y, _ in element['points']:
                assert abs(x) <= 20 + 1e-6 and abs(y) <= 10 + 1e-6
    with open(osp.join(out, 'meta.json')) as f:
        assert json.load(f)['settings']['pc_range'] == [-20, -10, -5, 20,
                                                        10, 3]
    proc = tool(repo_root, *args)  # finished: nothing to redo
    assert proc.returncode == 0 and 'val logs: 0log' in proc.stderr
    assert 'val: 1 logs, 4 frames' in proc.stdout


def test_errors_are_reported(repo_root, tmp_path):
    proc = tool(repo_root, '--root', str(tmp_path / 'none'), '--out',
                str(tmp_path / 'out'), '--no-images')
    assert proc.returncode != 0 and 'root not found' in proc.stderr
    split_file = tmp_path / 'split.json'
    split_file.write_text('[1, 2]')
    os.makedirs(tmp_path / 'root' / 'val')
    proc = tool(repo_root, '--root', str(tmp_path / 'root'), '--out',
                str(tmp_path / 'out'), '--split-file', str(split_file))
    assert proc.returncode != 0 and str(split_file) in proc.stderr
    assert not osp.exists(tmp_path / 'out')
