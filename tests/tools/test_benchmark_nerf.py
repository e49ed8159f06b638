"""tools/benchmark.py nerf: one JSON line of the MC-NeRF's speed."""
import json
import subprocess
import sys


def test_nerf_benchmark_prints_one_json_line(repo_root):
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', 'nerf',
         '--frames', '20'],
        capture_output=True, text=True, check=True)
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    figures = json.loads(lines[0])
    assert figures['benchmark'] == 'nerf' and figures['frames'] == 20
    assert figures['train_rays_per_second'] > 0
    assert figures['render_rays_per_second'] > 0
    assert 0 < figures['efficiency'] < 2
    assert figures['mlp_gflop_per_second'] > 0
