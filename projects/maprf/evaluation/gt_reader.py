"""The evaluators' one reader of the 3D GT (the metric, ``eval_map.py``,
the self-training report, analysis): a map JSON file read as GT, refused
inside the weak-supervision scope whatever its path or ``meta``."""
from typing import Sequence

from ..structures import MAP_CLASSES, MapJSON, check_gt_access, load_map_json

__all__ = ['load_gt']


def load_gt(path, classes: Sequence[str] = MAP_CLASSES) -> MapJSON:
    """A GT file, for measuring.

    Args:
        path (str): the GT (map JSON, e.g. ``DATA/gt/val.json``).
        classes (Sequence[str]): the class names (see
            :func:`load_map_json`).

    Returns:
        MapJSON: as :func:`load_map_json` reads it.

    Raises:
        GTAccessError: called inside the weak-supervision scope (a label
            generator, a self-training round, a weak dataset's labels).
        MapJSONError, FileNotFoundError: as :func:`load_map_json`.
    """
    check_gt_access(path, gt=True)
    return load_map_json(path, classes)
