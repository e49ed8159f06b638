"""run_shares and scene_workers: forked workers that share a process's
per-scene work, their results, errors and threads, and a killed process
that leaves no worker behind."""
import os
import os.path as osp
import signal
import subprocess
import sys
import textwrap
import time

import pytest
import torch

from projects.maprf.utils import run_shares, scene_workers, share_items
from projects.maprf.utils.thread_governor import process_cpus

REPO = osp.dirname(osp.dirname(osp.dirname(osp.abspath(__file__))))


def _who(k, shares):
    return k, shares, os.getpid(), torch.get_num_threads()


def test_every_share_runs_in_its_own_process():
    threads = torch.get_num_threads()
    results = run_shares(_who, 3)
    assert [r[:2] for r in results] == [(0, 3), (1, 3), (2, 3)]
    assert results[0][2] == os.getpid()
    assert len({r[2] for r in results}) == 3
    # this process gets its share of the threads, a forked worker one
    assert results[0][3] == max(1, threads // 3)
    assert [r[3] for r in results[1:]] == [1, 1]
    assert torch.get_num_threads() == threads  # restored


def test_the_shares_run_at_once(tmp_path):
    """Each share waits for all to have started: one after another, the
    first would wait in vain."""
    def work(k, shares):
        (tmp_path / str(k)).touch()
        deadline = time.monotonic() + 30
        while len(os.listdir(tmp_path)) < shares:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    assert run_shares(work, 3) == [True, True, True]


def test_one_worker_is_this_process():
    assert run_shares(_who, 1) == [(0, 1, os.getpid(),
                                    torch.get_num_threads())]


def _fails_in_share_1(k, shares):
    if k == 1:
        raise ValueError('scene s7: a malformed frame')
    return k


def test_a_workers_error_is_raised_here_with_its_type():
    with pytest.raises(ValueError, match='scene s7') as info:
        run_shares(_fails_in_share_1, 2)
    notes = '\n'.join(info.value.__notes__)
    assert 'in worker 1 of 2' in notes and '_fails_in_share_1' in notes


def _dies_in_share_1(k, shares):
    if k == 1:
        os._exit(3)
    return k


def test_a_worker_that_dies_without_a_word_is_an_error():
    with pytest.raises(RuntimeError, match='worker 1 of 2 ended with exit '
                       'code 3'):
        run_shares(_dies_in_share_1, 2)


def test_a_result_that_does_not_pickle_is_an_error():
    with pytest.raises(RuntimeError, match='worker 1 of 2 failed') as info:
        run_shares(lambda k, shares: lambda: k, 2)
    assert 'pickle' in '\n'.join(info.value.__notes__).lower()


def _share_0_fails(k, shares):
    if k == 0:
        raise KeyError('here')
    time.sleep(60)


def test_an_error_here_ends_the_workers():
    start = time.monotonic()
    with pytest.raises(KeyError):
        run_shares(_share_0_fails, 2)
    assert time.monotonic() - start < 30


def _gone(pid):
    """Whether process ``pid`` has ended (a zombie counts as ended)."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] == 'Z'
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not sys.platform.startswith('linux'),
                    reason='prctl(PR_SET_PDEATHSIG) is Linux')
def test_a_killed_process_leaves_no_worker(tmp_path):
    pid_file = str(tmp_path / 'worker.pid')
    script = textwrap.dedent(f'''
        import os, signal, time
        from projects.maprf.utils import run_shares

        def work(k, shares):
            if k == 1:
                with open({pid_file!r} + '.tmp', 'w') as f:
                    f.write(str(os.getpid()))
                os.rename({pid_file!r} + '.tmp', {pid_file!r})
                time.sleep(120)
            while not os.path.exists({pid_file!r}):
                time.sleep(0.05)
            os.kill(os.getpid(), signal.SIGKILL)

        run_shares(work, 2)
    ''')
    proc = subprocess.run([sys.executable, '-c', script], cwd=REPO,
                          timeout=120)
    assert proc.returncode == -signal.SIGKILL
    with open(pid_file) as f:
        worker = int(f.read())
    deadline = time.monotonic() + 20
    while not _gone(worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _gone(worker)


def test_scene_workers(monkeypatch):
    for name in ('RANK', 'WORLD_SIZE', 'SLURM_PROCID', 'SLURM_NTASKS'):
        monkeypatch.delenv(name, raising=False)
    assert scene_workers(3) == 3
    assert scene_workers(None) == min(8, len(process_cpus()),
                                      torch.get_num_threads())
    for bad in (0, -1, 1.5, True, '2'):
        with pytest.raises(ValueError, match='scene_workers'):
            scene_workers(bad)
    # the ranks of a run of several processes share the scenes already
    monkeypatch.setenv('RANK', '0')
    monkeypatch.setenv('WORLD_SIZE', '2')
    assert scene_workers(3) == 1 and scene_workers(None) == 1


def _mine(items, k):
    return k, items, os.getpid()


def test_items_are_dealt_among_at_most_as_many_shares():
    results = share_items(_mine, ['a', 'b', 'c', 'd', 'e'], 2)
    assert [r[:2] for r in results] == [(0, ['a', 'c', 'e']),
                                        (1, ['b', 'd'])]
    # fewer items than workers: no idle worker is forked
    assert share_items(_mine, ['a'], 4) == [(0, ['a'], os.getpid())]
    assert share_items(_mine, [], 4) == [(0, [], os.getpid())]
