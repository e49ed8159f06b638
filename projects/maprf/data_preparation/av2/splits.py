"""Which Argoverse 2 logs go to which split.

The original split is the dataset's folders (``ROOT/{train,val,test}/
<log_id>/``). A split file replaces it, e.g. a geographically disjoint
split (StreamMapNet's new AV2 split has 749 train and 149 val logs; the
list is not shipped here): a JSON object mapping log ids to split names,
``{"<log_id>": "train", ...}``, or split names to lists of log ids,
``{"train": ["<log_id>", ...], "val": [...]}`` (read by
:func:`..converters.split_file.load_split_file`). The logs are found in
any of the folders.
"""
import os
import os.path as osp
from typing import Dict, List, Optional, Sequence

from ..converters import load_split_file

__all__ = ['FOLDERS', 'find_logs']

#: The dataset's split folders.
FOLDERS = ('train', 'val', 'test')


def _listed(root: str) -> Dict[str, str]:
    """log id -> log folder, over the split folders present."""
    logs = {}
    for folder in FOLDERS:
        base = osp.join(root, folder)
        if osp.isdir(base):
            for name in sorted(os.listdir(base)):
                if osp.isdir(osp.join(base, name)):
                    logs.setdefault(name, osp.join(base, name))
    return logs


def find_logs(root: str, split_file: Optional[str] = None,
              splits: Optional[Sequence[str]] = None
              ) -> Dict[str, List[tuple]]:
    """The logs of each split to convert.

    Args:
        root (str): the dataset root (``ROOT/{train,val,test}/<log_id>``).
        split_file (str, optional): a split file (module docstring); None:
            the original split (the folders).
        splits (Sequence[str], optional): convert only these splits.

    Returns:
        dict[str, list[tuple]]: split -> sorted (log id, log folder).
    """
    if not osp.isdir(root):
        raise FileNotFoundError(f'Argoverse 2 root not found: {root}')
    if split_file is None:
        result = {}
        for folder in FOLDERS:
            base = osp.join(root, folder)
            if osp.isdir(base):
                result[folder] = [(n, osp.join(base, n))
                                  for n in sorted(os.listdir(base))
                                  if osp.isdir(osp.join(base, n))]
        source = f'{root} (folders {"/".join(FOLDERS)})'
    else:
        listed = _listed(root)
        mapping = load_split_file(split_file)
        missing = sorted(set(mapping) - set(listed))
        if missing:
            raise FileNotFoundError(
                f'{split_file}: {len(missing)} logs are not under {root}/'
                f'{{{",".join(FOLDERS)}}}, e.g. {missing[:3]}')
        result = {}
        for log in sorted(mapping):
            result.setdefault(mapping[log], []).append((log, listed[log]))
        source = split_file
    if splits:
        unknown = [s for s in splits if s not in result]
        if unknown:
            raise ValueError(f'no split {unknown} in {source} (has '
                             f'{sorted(result)})')
        result = {s: result[s] for s in splits}
    if not any(result.values()):
        raise FileNotFoundError(f'no Argoverse 2 logs in {source}')
    return result
