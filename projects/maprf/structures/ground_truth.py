"""What marks a map JSON file as the 3D GT, and the refusal to read one
inside the weak-supervision scope (:func:`weak_supervision`).

A GT file lies in a data root's ``gt/`` folder (``gt/<split>.json``,
``gt/parts/<split>/<scene>.json``) and, where a MapRF converter or the
synthetic world wrote it, records ``"ground_truth": true`` in its
``meta``, which a copy elsewhere keeps. :func:`load_map_json` refuses both
inside the scope; the evaluators' reader (``evaluation.load_gt``) refuses
any file there.
"""
import os
import os.path as osp
from typing import Optional

from ..utils import active_weak_supervision

__all__ = ['GT_FOLDER', 'GT_MARKER', 'GTAccessError', 'check_gt_access',
           'is_gt_path']

#: the folder of a data root that holds its GT
GT_FOLDER = 'gt'
#: the ``meta`` key that marks a GT file
GT_MARKER = 'ground_truth'


class GTAccessError(ValueError):
    """A weakly supervised stage asked for the 3D GT (a ValueError, as
    any input a run may not take, so the tools report it in one line)."""


def is_gt_path(path) -> bool:
    """Whether a path is a data root's GT file: in its ``gt/`` folder or
    a scene's part of it (``gt/parts/<split>/``), links followed."""
    parts = osp.realpath(os.fspath(path)).split(os.sep)
    return (parts[-2:-1] == [GT_FOLDER]
            or parts[-4:-2] == [GT_FOLDER, 'parts'])


def check_gt_access(path, meta: Optional[dict] = None,
                    gt: bool = False) -> None:
    """Refuses a GT read inside the weak-supervision scope.

    Args:
        path (str): the file asked for.
        meta (dict, optional): its ``meta``, once read (a marked copy of
            the GT is refused wherever it lies).
        gt (bool): the caller reads it as GT (every file is refused).

    Raises:
        GTAccessError: inside the scope, naming the file and what runs.
    """
    scope = active_weak_supervision()
    if scope is None:
        return
    marked = isinstance(meta, dict) and bool(meta.get(GT_MARKER))
    if gt or marked or is_gt_path(path):
        raise GTAccessError(
            f'{path}: the 3D GT may not be read while {scope} makes or '
            'reads weak training labels (the weak-supervision firewall); '
            'GT is for the evaluators and the fully supervised upper '
            'bound only')
