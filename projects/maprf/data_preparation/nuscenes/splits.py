"""Which nuScenes scenes go to which split.

The original split is the devkit's (``nuscenes.utils.splits``):
``v1.0-trainval`` gives ``train`` (700 scenes) and ``val`` (150),
``v1.0-mini`` gives the devkit's ``mini_train`` and ``mini_val`` (8 and 2
scenes), written as ``train`` and ``val`` so that configs work on either,
and ``v1.0-test`` gives ``test``. A split file replaces it
(:func:`..converters.split_file.load_split_file`, scene names as items):
``{"scene-0061": "val", ...}`` or ``{"train": ["scene-0001", ...],
...}``, e.g. the geographically disjoint split of Lilja et al. (CVPR
2024; its scene lists are public but not shipped here, see
docs/datasets.md). Listed scenes that the release's tables lack are left
out and counted (the mini release has 10 of the 1000).
"""
from typing import Dict, List, Optional, Sequence, Tuple

from ..converters import load_split_file

__all__ = ['VERSIONS', 'original_split', 'find_scenes']

#: Release -> output split -> the devkit's split.
VERSIONS = {
    'v1.0-trainval': {'train': 'train', 'val': 'val'},
    'v1.0-mini': {'train': 'mini_train', 'val': 'mini_val'},
    'v1.0-test': {'test': 'test'},
}


def original_split(version: str) -> Dict[str, List[str]]:
    """The devkit's scene lists of a release.

    Args:
        version (str): a key of :data:`VERSIONS`.

    Returns:
        dict[str, list[str]]: split -> scene names.
    """
    if version not in VERSIONS:
        raise ValueError(f'unknown nuScenes version {version!r} (one of '
                         f'{sorted(VERSIONS)})')
    try:
        from nuscenes.utils import splits
    except ImportError as e:
        raise ImportError(
            'the original nuScenes split needs the nuscenes devkit: pip '
            'install --no-deps nuscenes-devkit==1.2.0 (see '
            f'requirements/optional.txt), or pass a split file ({e})'
        ) from None
    lists = splits.create_splits_scenes()
    return {ours: list(lists[theirs])
            for ours, theirs in VERSIONS[version].items()}


def find_scenes(available: Sequence[str], version: str,
                split_file: Optional[str] = None,
                splits: Optional[Sequence[str]] = None
                ) -> Tuple[Dict[str, List[str]], Dict[str, int]]:
    """The scenes of each split to convert.

    Args:
        available (Sequence[str]): the scene names in the tables.
        version (str): the release, e.g. ``'v1.0-trainval'``.
        split_file (str, optional): a split file (module docstring); None:
            the original split.
        splits (Sequence[str], optional): convert only these splits (each
            must have a scene in the tables).

    Returns:
        tuple: ``scenes`` (split -> sorted scene names present in the
        tables; splits without any are left out) and ``missing`` (split ->
        how many listed scenes the tables lack).
    """
    if split_file is None:
        listed = original_split(version)
        source = f'the {version} split'
    else:
        listed = {}
        for scene, split in load_split_file(split_file, 'scene').items():
            listed.setdefault(split, []).append(scene)
        source = split_file
    if splits:
        unknown = [s for s in splits if s not in listed]
        if unknown:
            raise ValueError(f'no split {unknown} in {source} (has '
                             f'{sorted(listed)})')
        listed = {s: listed[s] for s in splits}
    available = set(available)
    scenes, missing = {}, {}
    for split, names in listed.items():
        present = sorted(set(names) & available)
        missing[split] = len(set(names)) - len(present)
        if present:
            scenes[split] = present
        elif splits:
            raise ValueError(f'split {split} of {source}: none of its '
                             f'{len(set(names))} scenes is in the tables')
    if not scenes:
        raise ValueError(f'none of the scenes of {source} is in the tables')
    return scenes, missing
