"""AtomicLocalBackend: mmengine's local writes go through a temporary file
(projects/maprf/engine/atomic_local_backend.py)."""
import os
import signal
import subprocess
import sys
import textwrap

import pytest
import torch
from mmengine.fileio import get_file_backend

from projects.maprf.compat import safe_torch_load
from projects.maprf.engine import AtomicLocalBackend

# Saves version 1 of a large checkpoint, says so, then saves version 2 over
# it (this save is killed while it writes).
SAVE_TWICE = textwrap.dedent('''
    import sys
    import torch
    import projects.maprf  # noqa: F401
    from mmengine.runner import save_checkpoint
    from projects.maprf.engine import save_checkpoint_atomic

    writer, path, numel = sys.argv[1], sys.argv[2], int(sys.argv[3])
    save = save_checkpoint if writer == 'mmengine' else save_checkpoint_atomic
    for version in (1, 2):
        save(dict(state_dict=dict(w=torch.full((numel, ), float(version)))),
             path)
        print(version, flush=True)
''')


def test_local_paths_get_the_atomic_backend(tmp_path):
    assert isinstance(get_file_backend(str(tmp_path)), AtomicLocalBackend)


def test_put_and_put_text_write_the_files(tmp_path):
    backend = AtomicLocalBackend()
    backend.put(b'\x00\x01', tmp_path / 'sub' / 'a.bin')
    backend.put_text('ok', str(tmp_path / 'b.txt'))
    assert (tmp_path / 'sub' / 'a.bin').read_bytes() == b'\x00\x01'
    assert backend.get_text(str(tmp_path / 'b.txt')) == 'ok'
    assert sorted(os.listdir(tmp_path)) == ['b.txt', 'sub']  # no temp left
    umask = os.umask(0o022)
    try:
        backend.put(b'', tmp_path / 'c.bin')  # the mode open() would give
        assert (tmp_path / 'c.bin').stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(umask)


@pytest.mark.parametrize('writer', ['mmengine', 'save_checkpoint_atomic'])
def test_save_killed_while_writing_leaves_previous_checkpoint(
        writer, tmp_path):
    """SIGKILL as soon as any file in the folder is partly written; the
    checkpoint's path then holds a whole version, never a part."""
    numel = 32 * 2**20  # 128 MiB of float32
    path = tmp_path / 'epoch_1.pth'
    proc = subprocess.Popen(
        [sys.executable, '-c', SAVE_TWICE, writer, str(path), str(numel)],
        stdout=subprocess.PIPE,
        text=True)
    try:
        lines = iter(proc.stdout.readline, '')
        assert '1' in (line.strip() for line in lines)  # version 1 saved
        full = path.stat().st_size
        partial = None
        while partial is None and proc.poll() is None:
            for entry in os.scandir(tmp_path):
                try:
                    size = entry.stat().st_size
                except FileNotFoundError:  # renamed meanwhile
                    continue
                if 0 < size < full:
                    proc.send_signal(signal.SIGKILL)
                    partial = (entry.name, size)
                    break
    finally:
        proc.kill()
        proc.wait()
    assert partial is not None, 'the second save finished unobserved'
    assert proc.returncode == -signal.SIGKILL
    weights = safe_torch_load(str(path))['state_dict']['w']
    assert weights.numel() == numel
    assert torch.all(weights == weights[0]) and weights[0] in (1.0, 2.0)
