"""The weak-supervision scope: the stretch of a process in which a weakly
supervised run makes or reads its training labels (label generators, a
self-training round, a weak dataset loading its label set), where no 3D
GT may be read. The GT readers check it (``structures/ground_truth.py``).

The scope is process-wide, not per thread, so that worker threads of a
stage are inside it too; scopes nest.
"""
import contextlib
from typing import Iterator, List, Optional

__all__ = ['active_weak_supervision', 'weak_supervision']

_SCOPES: List[List[str]] = []


@contextlib.contextmanager
def weak_supervision(what: str) -> Iterator[None]:
    """Runs the body inside the weak-supervision scope.

    Args:
        what (str): what runs there, for the errors of a refused read
            (e.g. ``'IPMLabeler'``, ``'self-training round 2'``).
    """
    entry = [what]  # found by identity: scopes may end out of order
    _SCOPES.append(entry)
    try:
        yield
    finally:
        del _SCOPES[next(i for i, e in enumerate(_SCOPES) if e is entry)]


def active_weak_supervision() -> Optional[str]:
    """What runs in the innermost weak-supervision scope, or None outside
    every scope."""
    return _SCOPES[-1][0] if _SCOPES else None
