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


def test_ipm_benchmark(repo_root):
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', 'ipm',
         '--frames', '20'],
        capture_output=True, text=True, check=True)
    figures = json.loads(proc.stdout)
    assert figures['benchmark'] == 'ipm' and figures['frames'] == 20
    for mode in ('flat', 'elevation_plane', 'elevation_trajectory'):
        assert figures[f'{mode}_seconds_per_frame'] > 0
        assert figures[f'{mode}_elements_per_frame'] > 1


def test_infer_benchmark(repo_root):
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', 'infer',
         '--frames', '20'],
        capture_output=True, text=True, check=True)
    figures = json.loads(proc.stdout)
    assert figures['benchmark'] == 'infer' and figures['cameras'] == 6
    assert figures['latency_seconds_per_frame'] > 0
    assert figures['batch4_seconds_per_frame'] > 0
    assert figures['parameters'] > 1e6



def _figures(repo_root, *args):
    """The one JSON line a benchmark prints."""
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', *args],
        capture_output=True, text=True, check=True)
    return json.loads(proc.stdout)


def test_world_benchmark(repo_root):
    figures = _figures(repo_root, 'world', '--frames', '2')
    assert figures['benchmark'] == 'world' and figures['frames'] == 8
    assert figures['boundary_lift_median_m'] > 0
    assert set(figures['elements_per_frame']) == {'divider', 'ped_crossing',
                                                  'boundary'}
    assert 0 <= figures['ring_split_frame_fraction'] <= 1
