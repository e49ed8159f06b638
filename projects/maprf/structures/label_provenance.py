"""The provenance of a label set (its map JSON ``meta``): what identifies
the data root it was made from, and how a recorded provenance is compared
with what a config asks for; which sets a weakly supervised run may read."""
import json
from typing import List, Optional

from .ground_truth import GT_MARKER

__all__ = ['IDENTITY_KEYS', 'data_identity', 'provenance_mismatches',
           'weak_label_problem']

#: The data root's ``meta.json`` keys that identify how it was made.
IDENTITY_KEYS = ('generator', 'source', 'seed', 'scenes', 'logs',
                 'settings')


def data_identity(data_meta: dict) -> Optional[dict]:
    """What identifies a data root: its ``meta.json`` entries
    :data:`IDENTITY_KEYS` (as JSON stores them), or None where it records
    none. A moved data root keeps its identity."""
    identity = {k: data_meta[k] for k in IDENTITY_KEYS if k in data_meta}
    return json.loads(json.dumps(identity)) if identity else None


def weak_label_problem(meta: dict) -> Optional[str]:
    """Why a label set may not train or feed a weakly supervised run, or
    None if it may: it must record the weak labeller that made it
    (``label_set``, as :class:`LabelSetWriter` writes), and not that it was
    made from the 3D GT (an ``oracle`` entry, as ``tools/nerf_oracle.py``
    writes). The GT files and hand-made sets record neither.

    Args:
        meta (dict): the label set's ``meta``.

    Returns:
        str or None: the reason, in a phrase.
    """
    if meta.get(GT_MARKER):
        return 'it is the 3D GT (its meta records ground_truth)'
    if 'oracle' in meta or str(meta.get('label_set', '')).startswith(
            'oracle'):
        return 'it was made from the 3D GT (an oracle set, for analysis)'
    if 'label_set' not in meta:
        return ('it records no weak labeller (label_set): the 3D GT or a '
                'hand-made set')
    return None


def provenance_mismatches(recorded: dict, expected: dict,
                          prefix: str = '') -> List[str]:
    """Where a recorded provenance differs from an expected one: every key
    of ``expected`` must be recorded with an equal value (dicts compare
    key by key, recursively, so an expectation may name a few settings).

    Args:
        recorded (dict): the label set's ``meta``.
        expected (dict): what is asked for (JSON-ready).
        prefix (str): key path of ``recorded`` within the whole meta.

    Returns:
        list[str]: one line per difference, ``key: recorded X, asked Y``.
    """
    out = []
    expected = json.loads(json.dumps(expected))
    for key, want in expected.items():
        name = f'{prefix}{key}'
        if key not in recorded:
            out.append(f'{name}: not recorded, asked {want!r}')
        elif isinstance(want, dict) and isinstance(recorded[key], dict):
            out += provenance_mismatches(recorded[key], want, f'{name}.')
        elif recorded[key] != want:
            out.append(f'{name}: recorded {recorded[key]!r}, asked {want!r}')
    return out
