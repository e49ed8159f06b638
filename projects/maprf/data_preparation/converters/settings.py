"""Settings of a conversion: the checks every converter's settings get, and
the data root's record of how it was made (``meta.json``), which a later
run must match to resume."""
import json
import os.path as osp

from ...utils import dump_json_atomic, read_json

__all__ = ['META_KEYS', 'check_common_settings', 'check_settings',
           'write_meta', 'record_meta']

#: The ``meta.json`` entries a resumed run must match.
META_KEYS = ('generator', 'version', 'settings', 'seed', 'scenes', 'logs')


def check_common_settings(settings) -> None:
    """Normalizes and checks the settings every converter has, in place:
    ``pc_range`` (x_min, y_min, z_min, x_max, y_max, z_max, metres),
    ``neighbour_offsets`` (seconds), ``image_scale`` (in (0, 1], relative
    to the cameras' full resolution), ``label_scale`` (> 0, likewise: above
    1 the labels are drawn finer than the cameras' pixels, for logs whose
    full resolution is coarse, such as a replay written as a sensor log)
    and ``annotator_distance`` (> 0, metres).

    Args:
        settings: a converter's settings dataclass.

    Raises:
        ValueError: a bad range, scale or distance.
    """
    settings.pc_range = tuple(float(v) for v in settings.pc_range)
    settings.neighbour_offsets = tuple(
        float(v) for v in settings.neighbour_offsets)
    r = settings.pc_range
    if len(r) != 6 or not all(r[i] < r[i + 3] for i in range(3)):
        raise ValueError(f'pc_range is x_min, y_min, z_min, x_max, y_max, '
                         f'z_max, got {r}')
    if not 0 < settings.image_scale <= 1:
        raise ValueError(f'image_scale must be in (0, 1], got '
                         f'{settings.image_scale}')
    if not settings.label_scale > 0:
        raise ValueError(f'label_scale must be > 0, got '
                         f'{settings.label_scale}')
    if not settings.annotator_distance > 0:
        raise ValueError(f'annotator_distance must be > 0, got '
                         f'{settings.annotator_distance}')


def check_settings(root: str, meta: dict) -> None:
    """Raises if ``root`` was made with other settings than ``meta``.

    Args:
        root (str): the data root (nothing to check without its
            ``meta.json``).
        meta (dict): what this run would record (:data:`META_KEYS` are
            compared).

    Raises:
        ValueError: other settings, or a ``meta.json`` that is not JSON
            (both naming the file).
    """
    path = osp.join(root, 'meta.json')
    if not osp.exists(path):
        return
    try:
        existing = read_json(path, 'data root description')
    except ValueError as e:
        raise ValueError(f'{e} Delete the data root to start over') from None
    if not isinstance(existing, dict):
        raise ValueError(f'{path}: not a data root description (a JSON '
                         'object); delete the data root to start over')
    meta = json.loads(json.dumps(meta))  # tuples as JSON stores them
    keys = [k for k in META_KEYS if k in meta]
    if any(existing.get(k) != meta.get(k) for k in keys):
        raise ValueError(
            f'{path}: the data root was made with other world settings '
            f'({ {k: existing.get(k) for k in keys} }) than asked '
            f'({ {k: meta.get(k) for k in keys} }); delete the folder or '
            'point data_root elsewhere')


def write_meta(root: str, meta: dict) -> None:
    """Writes ``<root>/meta.json`` (atomically) unless it exists.

    Args:
        root (str): the data root.
        meta (dict): how it is made (JSON-ready).
    """
    path = osp.join(root, 'meta.json')
    if not osp.exists(path):
        dump_json_atomic(meta, path, indent=1)


def record_meta(root: str, **entries) -> None:
    """Adds measured entries (e.g. ``ego_height``) to ``<root>/meta.json``
    (atomically); :data:`META_KEYS` cannot be changed this way.

    Args:
        root (str): the data root (its ``meta.json`` must exist).
        **entries: JSON-ready values.
    """
    fixed = set(entries) & set(META_KEYS)
    if fixed:
        raise ValueError(f'record_meta cannot change {sorted(fixed)}')
    path = osp.join(root, 'meta.json')
    meta = read_json(path, 'data root description')
    meta.update(entries)
    dump_json_atomic(meta, path, indent=1)
