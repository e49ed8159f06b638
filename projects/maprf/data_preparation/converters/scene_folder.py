"""A scene's folder of a data root, swapped in whole: a scene is written
into ``<split>/.<scene>.partial/`` and renamed to ``<split>/<scene>/``
when complete, so an interrupted or failed run leaves no half-written
scene (and an older finished one stays as it was)."""
import contextlib
import os
import os.path as osp
import shutil

__all__ = ['scene_folder']


@contextlib.contextmanager
def scene_folder(root: str, split: str, scene: str):
    """A fresh ``<split>/.<scene>.partial/`` folder that replaces
    ``<split>/<scene>/`` when the block ends without error, and is removed
    when it raises (or is interrupted).

    Args:
        root (str): the data root.
        split (str): the split.
        scene (str): the scene's folder name.

    Yields:
        str: the partial folder to write into.
    """
    final = osp.join(root, split, scene)
    partial = osp.join(root, split, f'.{scene}.partial')
    trash = osp.join(root, split, f'.{scene}.old')
    for leftover in (partial, trash):
        shutil.rmtree(leftover, ignore_errors=True)
    try:
        os.makedirs(partial)
        yield partial
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    # an old scene is renamed away first: no crash leaves a half-deleted
    # scene under the final name
    if osp.exists(final):
        os.replace(final, trash)
    os.replace(partial, final)
    shutil.rmtree(trash, ignore_errors=True)
