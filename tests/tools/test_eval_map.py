import json
import subprocess
import sys

import pytest


def eval_map(repo_root, *args):
    return subprocess.run(
        [sys.executable, f'{repo_root}/tools/eval_map.py', *args],
        capture_output=True,
        text=True)


@pytest.mark.parametrize('name, dims', [('bev', '2'), ('3d', '3')])
def test_cli_matches_expected_and_writes_result(repo_root, tmp_path,
                                                metric_case, name, dims):
    pred, gt, expected = metric_case(name)
    out = str(tmp_path / 'result.json')
    proc = eval_map(repo_root, pred, gt, '--dims', dims, '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert 'ped_crossing' in proc.stdout and 'mAP' in proc.stdout
    result = json.load(open(out))
    assert set(result) >= {'mAP', 'AP', 'class_AP', 'settings'}
    assert result['mAP'] == pytest.approx(expected['mAP'], abs=1e-6)
    assert result['AP']['boundary']['1.0'] == pytest.approx(
        expected['AP']['boundary']['1.0'], abs=1e-6)
    assert result['settings']['dims'] == int(dims)
    assert result['settings']['thresholds'] == [0.5, 1.0, 1.5]


def test_cli_errors_name_the_file(repo_root, tmp_path, metric_case):
    pred, gt, _ = metric_case('bev')
    proc = eval_map(repo_root, pred, gt, '--dims', '3')
    assert proc.returncode != 0 and 'needs 3-D points' in proc.stderr
    bad = tmp_path / 'bad.json'
    bad.write_text('{"samples": [{"token": "x/0", "elements": '
                   '[{"label": "tree", "points": [[0, 0], [1, 1]]}]}]}')
    proc = eval_map(repo_root, str(bad), gt)
    assert proc.returncode != 0
    assert str(bad) in proc.stderr and "unknown class 'tree'" in proc.stderr
    other = tmp_path / 'other_split.json'
    other.write_text('{"samples": [{"token": "other/0", "elements": []}]}')
    proc = eval_map(repo_root, str(other), gt)
    assert proc.returncode != 0 and "not in the GT, e.g. ['other/0']" in (
        proc.stderr)


def test_cli_distances_of_the_gt_itself_are_zero(repo_root, tmp_path,
                                                 metric_case):
    _, gt, _ = metric_case('3d')
    out = str(tmp_path / 'result.json')
    proc = eval_map(repo_root, gt, gt, '--distances', '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert 'covered 1.0' in proc.stdout
    distances = json.load(open(out))['distances']
    assert distances['settings']['dims'] == 3
    for name in ('divider', 'ped_crossing', 'boundary'):
        if distances[name]['elements']:
            assert distances[name]['median'] == pytest.approx(0, abs=1e-9)
            assert distances[name]['covered']['0.5'] == 1.0
