"""File I/O helpers: atomic writes (a reader never sees a half-written
file) and JSON reading whose errors name the file."""
import contextlib
import gzip
import hashlib
import json
import os
import tempfile

__all__ = ['atomic_write', 'dump_json_atomic', 'file_digest', 'read_json']


def _umask():
    """The process's umask (set to 077, at worst stricter, for an instant
    while it is read)."""
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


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
            os.fchmod(fd, 0o666 & ~_umask())  # as open() makes it, not 600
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


def read_json(path, what: str = 'JSON file'):
    """Reads a JSON file (gzip-compressed if its name ends in ``.gz``);
    errors name the file. Only JSON is parsed: nothing is unpickled.

    Args:
        path (str): the file.
        what (str): what the file is, for messages, e.g. ``'split file'``.

    Returns:
        The decoded JSON value (dict, list, str, number, bool or None).

    Raises:
        FileNotFoundError: no such file (naming ``what`` and the path).
        ValueError: the file is not valid JSON, UTF-8 or gzip: truncated or
            corrupt (naming the path and ``what``).
    """
    opener = gzip.open if os.fspath(path).endswith('.gz') else open
    try:
        with opener(path, 'rt', encoding='utf-8') as f:
            return json.load(f)
    except FileNotFoundError:
        raise FileNotFoundError(f'{what} not found: {path}') from None
    except (json.JSONDecodeError, UnicodeDecodeError, EOFError,
            gzip.BadGzipFile) as e:
        raise ValueError(f'{path} ({what}): not valid JSON ({e}); a '
                         'truncated or corrupt file?') from None


def file_digest(path: str) -> str:
    """The first 16 hex digits of a file's SHA-256 (what identifies a
    checkpoint in provenance)."""
    digest = hashlib.sha256()
    with open(path, 'rb') as f:
        for block in iter(lambda: f.read(1 << 20), b''):
            digest.update(block)
    return digest.hexdigest()[:16]
