import json
import subprocess
import sys


def test_eval_benchmark_prints_one_json_line(repo_root):
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', 'eval',
         '--frames', '20'],
        capture_output=True, text=True, check=True)
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    figures = json.loads(lines[0])
    assert figures['benchmark'] == 'eval' and figures['frames'] == 20
    assert figures['bev_seconds'] > 0 and 0 < figures['3d_mAP'] < 1
