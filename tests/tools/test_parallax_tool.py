import json
import subprocess
import sys

from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                       create_synthetic)


def test_plane_angles_of_a_world(repo_root, tmp_path):
    root = str(tmp_path / 'world')
    create_synthetic(root, WorldSettings(frames=20), dict(train=1), seed=0,
                     progress=False)
    out = str(tmp_path / 'parallax.json')
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/parallax.py', '--data', root,
         '--offsets', '-1', '1', '--every', '2', '--out', out],
        capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    figures = json.load(open(out))['figures']
    assert set(figures) == {'-1.0', '1.0', 'best'}
    divider = figures['best']['divider']
    assert divider['segments'] > 0 and 0 <= divider['median'] <= 90
    assert 0 <= divider['below_1'] <= divider['below_3'] <= 1
    # every segment seen at either offset counts for the best of them
    assert divider['segments'] >= max(figures[k]['divider']['segments']
                                      for k in ('-1.0', '1.0'))
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/parallax.py', '--data', root,
         '--camera', 'CAM_ROOF'], capture_output=True, text=True)
    assert proc.returncode != 0 and "no camera 'CAM_ROOF'" in proc.stderr
