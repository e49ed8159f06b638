"""A split of a data root, assembled from its finished scenes.

Layout (every converter and the synthetic generator)::

    meta.json                     how the data root was made (:mod:`.settings`)
    infos/<split>.json            the frames of a split (:mod:`..info_schema`)
    gt/<split>.json               GT map of a split (map JSON; evaluators only)
    gt/parts/<split>/<scene>.json GT of one scene (kept for resuming)
    <split>/<scene>/frames.json   a finished scene's frames
    <split>/<scene>/<frame>/      its images and 2D labels

A scene counts as finished when both its ``frames.json`` and its GT part
exist; a split's two files are written (atomically) once all its scenes
are finished.
"""
import os.path as osp
from typing import Iterable, List, Optional, Sequence

import numpy as np

from ...structures import GT_MARKER, MAP_CLASSES, MapJSONSample, dump_map_json
from ...utils import dump_json_atomic, read_json

__all__ = ['neighbour_frames', 'gt_part_path', 'write_scene_files',
           'scene_done', 'read_scene_frames', 'assemble_split']


def neighbour_frames(timestamps: np.ndarray,
                     offsets: Sequence[float]) -> List[dict]:
    """Per frame and offset, the frame nearest to t + offset within the
    scene on that side (at least a quarter of the offset away), or None.

    Args:
        timestamps (ndarray): (T,) the scene's frame times, seconds.
        offsets (Sequence[float]): auxiliary offsets, seconds.

    Returns:
        list[dict]: per frame ``str(offset)`` -> frame index or None.
    """
    out = []
    for t in timestamps:
        row = {}
        for offset in offsets:
            target = t + offset
            side = (timestamps - t) * np.sign(offset) >= abs(offset) / 4
            if not side.any():
                row[str(offset)] = None
                continue
            candidates = np.flatnonzero(side)
            row[str(offset)] = int(candidates[np.argmin(
                np.abs(timestamps[candidates] - target))])
        out.append(row)
    return out


def gt_part_path(root: str, split: str, scene: str) -> str:
    """``<root>/gt/parts/<split>/<scene>.json``, a scene's GT."""
    return osp.join(root, 'gt', 'parts', split, f'{scene}.json')


def write_scene_files(root: str, split: str, scene: str, folder: str,
                      frames: List[dict], gt: Iterable[MapJSONSample],
                      source: str, extra: Optional[dict] = None) -> None:
    """Writes a scene's GT part and its ``frames.json`` (into the scene's
    partial folder; both atomically, the GT first).

    Args:
        root (str): the data root.
        split (str): the split.
        scene (str): the scene's name.
        folder (str): the scene's partial folder (:func:`scene_folder`).
        frames (list[dict]): the frame entries.
        gt (Iterable[MapJSONSample]): the frames' GT, ego frames.
        source (str): the GT part's ``meta.source``.
        extra (dict, optional): further entries of ``frames.json``
            (JSON-ready), after ``scene`` and ``frames``.
    """
    dump_map_json(gt_part_path(root, split, scene), gt,
                  meta={'source': source, GT_MARKER: True}, with_scores=False)
    dump_json_atomic(dict(scene=scene, frames=frames, **(extra or {})),
                     osp.join(folder, 'frames.json'))


def scene_done(root: str, split: str, scene: str) -> bool:
    """Whether a scene of a split was written completely (frames and GT
    part)."""
    return (osp.isfile(osp.join(root, split, scene, 'frames.json'))
            and osp.isfile(gt_part_path(root, split, scene)))


def read_scene_frames(root: str, split: str, scene: str) -> dict:
    """A finished scene's ``frames.json`` (``scene``, ``frames`` and the
    converter's own entries)."""
    return read_json(osp.join(root, split, scene, 'frames.json'),
                     f'frames of scene {scene}')


def assemble_split(root: str, split: str, scenes: Iterable[str],
                   meta: dict) -> None:
    """Joins finished scenes into ``gt/<split>.json`` and then
    ``infos/<split>.json`` (both written atomically; the info file's
    existence says the split is whole).

    Args:
        root (str): the data root.
        split (str): the split.
        scenes (Iterable[str]): scene names in order.
        meta (dict): settings recorded in both files.
    """
    frames, gt_samples = [], []
    for scene in scenes:
        frames += read_scene_frames(root, split, scene)['frames']
        gt_samples += read_json(gt_part_path(root, split, scene),
                                f'GT of scene {scene}')['samples']
    gt = dict(
        meta={'classes': list(MAP_CLASSES), 'frame': 'ego', 'dims': 3,
              'source': f'{meta.get("source", "synthetic")} GT, {split}',
              GT_MARKER: True},
        samples=gt_samples)
    dump_json_atomic(gt, osp.join(root, 'gt', f'{split}.json'))
    # the info file last: once it exists, the split is whole
    dump_json_atomic(dict(meta=dict(meta, split=split), frames=frames),
                     osp.join(root, 'infos', f'{split}.json'))
