"""Atomic file writing: a reader never sees a half-written file."""
import contextlib
import json
import os
import tempfile

__all__ = ['atomic_write', 'dump_json_atomic']


@contextlib.contextmanager
def atomic_write(path, mode='w', encoding='utf-8'):
    """Opens a temporary file beside ``path``; on success renames it onto
    ``path`` (atomic on POSIX), on error removes it and leaves ``path`` as it
    was.

    Args:
        path (str): the destination file; its folder is created if missing.
        mode (str): ``'w'`` (text) or ``'wb'`` (binary).
        encoding (str): text encoding, ignored in binary mode.

    Yields:
        file: the open temporary file.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        dir=folder, prefix=f'.{os.path.basename(path)}.', suffix='.tmp')
    try:
        with os.fdopen(
                fd, mode, encoding=None if 'b' in mode else encoding) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise


def dump_json_atomic(obj, path, **kwargs):
    """Writes ``obj`` as JSON to ``path`` atomically (see
    :func:`atomic_write`); ``kwargs`` go to :func:`json.dump`."""
    with atomic_write(path) as f:
        json.dump(obj, f, **kwargs)
