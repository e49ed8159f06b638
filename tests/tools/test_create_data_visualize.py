import os.path as osp
import subprocess
import sys

import cv2


def tool(repo_root, name, *args):
    return subprocess.run([sys.executable, f'{repo_root}/tools/{name}', *args],
                          capture_output=True, text=True)


def test_create_synthetic_and_draw_a_frame(repo_root, tmp_path):
    out = str(tmp_path / 'syn')
    proc = tool(repo_root, 'create_data.py', 'synthetic', '--out', out,
                '--scenes', '1', '--val-scenes', '1', '--frames', '20',
                '--image-scale', '0.03', '--terrain', 'mixed')
    assert proc.returncode == 0, proc.stderr
    assert 'scenes' in proc.stderr  # the progress bar
    for split in ('train', 'val'):
        assert osp.isfile(osp.join(out, 'gt', f'{split}.json'))
        assert osp.isfile(osp.join(out, 'infos', f'{split}.json'))
    png = str(tmp_path / 'frame.png')
    proc = tool(repo_root, 'visualize.py', out, '--split', 'val', '--token',
                'syn-val-0000/010', '--out', png)
    assert proc.returncode == 0, proc.stderr
    image = cv2.imread(png)
    assert image is not None and image.shape[1] > 1000


def test_errors_are_reported(repo_root, tmp_path):
    proc = tool(repo_root, 'create_data.py', 'synthetic', '--out',
                str(tmp_path / 'x'), '--frames', '10')
    assert proc.returncode != 0 and '20 to 100 frames' in proc.stderr
    proc = tool(repo_root, 'visualize.py', str(tmp_path / 'nothing'))
    assert proc.returncode != 0 and 'info file not found' in proc.stderr
