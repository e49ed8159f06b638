"""Names read from data that become file or folder names (split names,
scene names, log ids): checked, so that no input can write outside the
data root or make a hidden or odd file."""
import re

__all__ = ['MAX_NAME_LENGTH', 'check_path_name']

#: The longest name, characters (a scene folder's temporary name adds
#: ``.`` and ``.partial`` to it, within the usual 255-byte limit).
MAX_NAME_LENGTH = 200
_SAFE = re.compile(r'[A-Za-z0-9_-][A-Za-z0-9_.-]*')


def check_path_name(name, what: str) -> str:
    """Returns ``name`` if it is safe as one file or folder name: ASCII
    letters, digits, ``-``, ``_`` and ``.``, not starting with ``.``,
    without ``..``, at most :data:`MAX_NAME_LENGTH` characters.

    Args:
        name (str): the name, e.g. a split or scene name read from a file.
        what (str): where it comes from and what it is, for the error,
            e.g. ``'splits.json: split name'``.

    Returns:
        str: ``name``.

    Raises:
        ValueError: not such a name (path separators, ``..``, NUL, a
            leading ``.``, other characters, empty or too long); the
            message names ``what`` and the name.
    """
    if (not isinstance(name, str) or len(name) > MAX_NAME_LENGTH
            or '..' in name or not _SAFE.fullmatch(name)):
        raise ValueError(
            f'{what} {name!r} cannot be a file name (only letters, digits, '
            "'-', '_' and '.', not starting with '.', no '..', at most "
            f'{MAX_NAME_LENGTH} characters)')
    return name
