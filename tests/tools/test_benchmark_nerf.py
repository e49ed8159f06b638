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


def test_busy_benchmark_times_the_fields_training(repo_root):
    """``busy --stage nerf``: a round's MC-NeRF steps quiet, beside a
    competing process and quiet again, with the round's governor."""
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', 'busy',
         '--stage', 'nerf', '--frames', '20', '--iters', '1', '--warmup',
         '1'], capture_output=True, text=True, check=True)
    figures = json.loads(proc.stdout)
    assert figures['stage'] == 'nerf' and figures['thread_governor']
    assert 'self_training' in figures and 'config' not in figures
    for phase in ('quiet', 'busy', 'quiet_after'):
        assert figures[f'{phase}_seconds_per_iter'] > 0
        assert 1 <= figures[f'{phase}_threads'] <= figures['max_threads']
    assert figures['ratio'] > 0
