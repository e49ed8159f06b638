"""Split files: which item (an Argoverse 2 log id, a nuScenes scene name)
goes to which split, replacing a dataset's original split.

A split file is a JSON object mapping items to split names,
``{"<item>": "train", ...}``, or split names to lists of items,
``{"train": ["<item>", ...], "val": [...]}``. Split names and items become
folder names of the data root, so each must be a safe file name
(:func:`check_path_name`).
"""
from typing import Dict

from ...utils import check_path_name, read_json

__all__ = ['load_split_file']


def load_split_file(path: str, item: str = 'log') -> Dict[str, str]:
    """Reads a split file.

    Args:
        path (str): the JSON file.
        item (str): what the file lists, for messages ('log' ids of
            Argoverse 2, 'scene' names of nuScenes).

    Returns:
        dict[str, str]: item -> split name.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not JSON, not in either form, an item in two splits,
            or a split name or item that is not a safe file name (naming
            the file and the name).
    """
    spec = read_json(path, 'split file')
    if not isinstance(spec, dict) or not spec:
        raise ValueError(f'{path}: a split file is a non-empty JSON object')
    if all(isinstance(v, list) for v in spec.values()):
        mapping = {}
        for split, names in spec.items():
            for name in names:
                name = str(name)
                if name in mapping and mapping[name] != split:
                    raise ValueError(f'{path}: {item} {name} is in the '
                                     f'splits {mapping[name]} and {split}')
                mapping[name] = split
    elif all(isinstance(v, str) for v in spec.values()):
        mapping = dict(spec)
    else:
        raise ValueError(f'{path}: values must all be split names ({item} '
                         f'-> split) or all lists of {item}s (split -> '
                         f'{item}s)')
    for name, split in mapping.items():
        check_path_name(split, f'{path}: split name')
        check_path_name(name, f'{path}: {item}')
    return mapping
