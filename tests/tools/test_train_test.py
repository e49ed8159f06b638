"""The toy config end to end, as a user runs it: train, resume, test with
--out, and a 2-process run under torchrun (gloo on CPU) whose ranks end
with identical weights after training on disjoint shares of the frames."""
import glob
import os
import os.path as osp
import re
import socket
import subprocess
import sys

from projects.maprf.compat import safe_torch_load
from projects.maprf.structures import load_map_json
from projects.maprf.utils import read_json
from rank_record_hook import record_file, state_dict_digest

CONFIG = 'configs/toy/toy_cpu.py'
# the toy config with the test-only RankRecordHook (tests/rank_record_hook.py)
RECORDED = 'tests/tools/configs/toy_cpu_rank_record.py'


def run(repo_root, cwd, *args, timeout=300):
    paths = [osp.join(repo_root, 'tests'), os.environ.get('PYTHONPATH')]
    env = dict(os.environ, PYTHON=sys.executable, OMP_NUM_THREADS='1',
               PYTHONPATH=os.pathsep.join(p for p in paths if p))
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


def rank_records(work):
    """The two processes' RankRecordHook records, by rank."""
    return [read_json(record_file(work, rank), 'rank record')
            for rank in range(2)]


def check_ranks_agree(work, checkpoint, epochs, train_tokens):
    """Both ranks end with the checkpoint's weights, and in each epoch
    they trained on disjoint frames that together are the training set."""
    records = rank_records(work)
    assert [sorted(r['frames']) for r in records] == [
        [str(e) for e in epochs]] * 2
    saved = state_dict_digest(safe_torch_load(checkpoint)['state_dict'])
    assert [r['weights'] for r in records] == [saved, saved]
    for epoch in epochs:
        seen = [r['frames'][str(epoch)] for r in records]
        assert [len(s) for s in seen] == [len(train_tokens) // 2] * 2
        assert not set(seen[0]) & set(seen[1])
        assert set(seen[0]) | set(seen[1]) == train_tokens


def test_two_process_cpu_training_and_resume(repo_root, tmp_path):
    work = str(tmp_path / 'work')
    env_args = ['env', f'PORT={free_port()}']
    config = osp.join(repo_root, RECORDED)
    out = run(repo_root, tmp_path, *env_args, 'bash',
              osp.join(repo_root, 'tools/dist_train.sh'), config, '2',
              '--work-dir', work)
    assert 'Distributed training: True' in out
    assert len(val_maps(out)) == 2
    assert osp.exists(tmp_path / 'data/toy/gt/val.json')  # cwd-relative
    assert osp.exists(osp.join(work, 'epoch_2.pth'))
    train_tokens = set(load_map_json(str(tmp_path / 'data/toy/gt/train.json'))
                       .samples)
    assert len(train_tokens) == 512
    check_ranks_agree(work, osp.join(work, 'epoch_2.pth'), (0, 1),
                      train_tokens)
    out = run(repo_root, tmp_path, *env_args, 'bash',
              osp.join(repo_root, 'tools/dist_train.sh'), config, '2',
              '--work-dir', work, '--resume', '--cfg-options',
              'train_cfg.max_epochs=3')
    assert 'resumed epoch: 2' in out
    assert len(glob.glob(osp.join(work, 'epoch_*.pth'))) == 3
    check_ranks_agree(work, osp.join(work, 'epoch_3.pth'), (2, ),
                      train_tokens)
