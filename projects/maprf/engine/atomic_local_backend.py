"""mmengine's local file backend, writing every file atomically."""
from mmengine.fileio import LocalBackend

from ..utils import atomic_write

__all__ = ['AtomicLocalBackend']


class AtomicLocalBackend(LocalBackend):
    """mmengine's :class:`~mmengine.fileio.LocalBackend` whose ``put`` and
    ``put_text`` write a temporary file beside the destination and rename it
    onto it (:func:`projects.maprf.utils.atomic_write`): whoever reads the
    path, a resumed run included, finds the old file or the new one, never
    a part. Registered as mmengine's ``'local'`` backend (paths without a
    scheme) by :func:`projects.maprf.engine.make_checkpoint_writes_atomic`,
    so ``mmengine.runner.save_checkpoint`` writes ``epoch_N.pth``,
    ``iter_N.pth`` and ``best_*.pth`` through it.
    """

    def put(self, obj, filepath):
        """Writes ``obj`` to ``filepath`` atomically.

        Args:
            obj (bytes): the file's content.
            filepath (str | Path): the destination; its folder is created
                if missing.
        """
        with atomic_write(filepath, 'wb') as f:
            f.write(obj)

    def put_text(self, obj, filepath, encoding='utf-8'):
        """Writes the text ``obj`` to ``filepath`` atomically.

        Args:
            obj (str): the file's content.
            filepath (str | Path): the destination; its folder is created
                if missing.
            encoding (str): text encoding.
        """
        with atomic_write(filepath, 'w', encoding=encoding) as f:
            f.write(obj)
