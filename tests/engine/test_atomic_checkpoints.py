"""Atomic checkpoints (projects/maprf/engine/atomic_checkpoints.py): a save
that fails or is killed half-way leaves the previous checkpoint loadable
and ``last_checkpoint`` naming a complete file, and the toy run resumes."""
import os
import os.path as osp
import re
import signal
import subprocess
import sys
import textwrap

import pytest
import torch
from mmengine.hooks import checkpoint_hook

from projects.maprf.compat import safe_torch_load
from projects.maprf.engine import save_checkpoint_atomic

ROOT = osp.dirname(osp.dirname(osp.dirname(osp.abspath(__file__))))
CONFIG = 'configs/toy/toy_cpu.py'

# Runs tools/train.py and SIGKILLs the process when the NTH file named
# TARGET is about to take its name (its content is complete in a temporary
# file): a kill after the data is written and before the rename.
KILLED_TRAIN = textwrap.dedent('''
    import os
    import runpy
    import signal
    import sys

    target, nth = sys.argv[1], int(sys.argv[2])
    sys.argv = sys.argv[3:]
    seen = 0
    real_replace = os.replace


    def replace(src, dst, *args, **kwargs):
        global seen
        if os.path.basename(dst) == target:
            seen += 1
            if seen == nth:
                os.kill(os.getpid(), signal.SIGKILL)
        return real_replace(src, dst, *args, **kwargs)


    os.replace = replace
    runpy.run_path(sys.argv[0], run_name='__main__')
''')


class Unpicklable:

    def __reduce__(self):
        raise RuntimeError('cannot pickle this')


def test_save_checkpoint_atomic_round_trip(tmp_path):
    path = str(tmp_path / 'round' / 'state.pth')
    save_checkpoint_atomic(dict(round=2, w=torch.arange(3.0)), path)
    loaded = safe_torch_load(path)
    assert loaded['round'] == 2 and loaded['w'].tolist() == [0.0, 1.0, 2.0]


def test_save_that_fails_half_way_keeps_the_previous_file(tmp_path):
    path = str(tmp_path / 'state.pth')
    save_checkpoint_atomic(dict(w=torch.ones(1000)), path)
    with pytest.raises(RuntimeError, match='cannot pickle'):
        # the tensor's data is written before the second entry fails
        save_checkpoint_atomic(dict(w=torch.zeros(1000), x=Unpicklable()),
                               path)
    assert torch.equal(safe_torch_load(path)['w'], torch.ones(1000))
    assert os.listdir(tmp_path) == ['state.pth']


def test_last_checkpoint_pointer_is_written_atomically(tmp_path):
    path = str(tmp_path / 'last_checkpoint')
    with checkpoint_hook.open(path, 'w') as f:
        f.write('work/epoch_1.pth')
    with pytest.raises(OSError):
        with checkpoint_hook.open(path, 'w') as f:
            f.write('work/epoch_')
            raise OSError('disk full')
    with checkpoint_hook.open(path) as f:
        assert f.read() == 'work/epoch_1.pth'
    assert os.listdir(tmp_path) == ['last_checkpoint']


def train(repo_root, cwd, *args, prefix=()):
    proc = subprocess.run(
        [sys.executable, *prefix,
         osp.join(repo_root, 'tools/train.py'),
         osp.join(repo_root, CONFIG), *args],
        cwd=cwd,
        env=dict(os.environ, OMP_NUM_THREADS='1'),
        capture_output=True,
        text=True,
        timeout=300)
    return proc.returncode, proc.stdout + proc.stderr


def val_maps(output):
    return [float(m) for m in re.findall(r'chamfer/bev/mAP: ([0-9.]+)',
                                         output)]


@pytest.fixture(scope='module')
def uninterrupted_maps(tmp_path_factory):
    cwd = tmp_path_factory.mktemp('uninterrupted')
    code, out = train(ROOT, cwd, '--work-dir', str(cwd / 'work'))
    assert code == 0, out[-3000:]
    return val_maps(out)


@pytest.mark.parametrize('target,nth', [('epoch_2.pth', 1),
                                        ('last_checkpoint', 2)])
def test_train_killed_while_saving_epoch_2_resumes(target, nth, repo_root,
                                                   tmp_path,
                                                   uninterrupted_maps):
    work = str(tmp_path / 'work')
    wrapper = str(tmp_path / 'killed_train.py')
    with open(wrapper, 'w') as f:
        f.write(KILLED_TRAIN)
    code, out = train(
        repo_root, tmp_path, '--work-dir', work,
        prefix=(wrapper, target, str(nth)))
    assert code == -signal.SIGKILL, out[-3000:]
    assert 'Saving checkpoint at 2 epochs' in out
    assert val_maps(out) == uninterrupted_maps[:1]  # epoch 2's comes later
    with open(osp.join(work, 'last_checkpoint')) as f:
        assert f.read() == osp.join(work, 'epoch_1.pth')
    assert safe_torch_load(osp.join(work, 'epoch_1.pth'))['meta']['epoch'] == 1
    if target == 'epoch_2.pth':
        assert not osp.exists(osp.join(work, 'epoch_2.pth'))
    else:
        assert safe_torch_load(osp.join(work,
                                        'epoch_2.pth'))['meta']['epoch'] == 2

    code, out = train(repo_root, tmp_path, '--work-dir', work, '--resume')
    assert code == 0, out[-3000:]
    assert 'resumed epoch: 1' in out
    assert val_maps(out) == uninterrupted_maps[1:]  # epoch 2, as unbroken
    with open(osp.join(work, 'last_checkpoint')) as f:
        assert f.read() == osp.join(work, 'epoch_2.pth')
    assert safe_torch_load(osp.join(work, 'epoch_2.pth'))['meta']['epoch'] == 2
