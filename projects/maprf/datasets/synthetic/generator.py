"""Writes synthetic (or replayed) scenes to disk, resumably.

Layout of a data root::

    meta.json                     world settings and camera rig
    infos/<split>.json            the frames of a split (sample contract)
    gt/<split>.json               GT map of a split (evaluators only)
    gt/parts/<split>/<scene>.json GT of one scene (kept for resuming)
    <split>/<scene>/frames.json   a finished scene's frames
    <split>/<scene>/<frame>/<camera>.jpg, <camera>_semantic.png,
                                  <camera>_instance.png

A scene is written into ``<split>/.<scene>.partial/`` and renamed when
complete, so an interrupted run leaves no half-written scene; running again
skips finished scenes and redoes the rest.
"""
import json
import os
import os.path as osp
import shutil
from typing import Callable, Iterable, List

import cv2
import numpy as np
from tqdm import tqdm

from ...structures import MAP_CLASSES, clip_polyline, dump_map_json
from ...structures.map_json import MapJSONSample
from ...utils import atomic_write, dump_json_atomic
from .labels2d import project_labels
from .renderer import Renderer
from .rigs import CameraRig
from .scene import WorldSettings

__all__ = ['frame_elements', 'write_scene', 'assemble_split',
           'generate_split', 'neighbour_frames', 'scene_done']

SPLIT_IDS = {'train': 0, 'val': 1, 'test': 2}
#: Shorter GT pieces (XY) are dropped, metres.
MIN_PIECE = 0.5


def frame_elements(elements, ego2global: np.ndarray, pc_range) -> list:
    """The world's map elements in one frame's ego frame, clipped to the
    perception range.

    Args:
        elements (list[WorldElement]): the scene's elements, world frame.
        ego2global (ndarray): (4, 4) the frame's pose.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max, z_max.

    Returns:
        list[tuple]: (instance id, class id, points (V, 3) ego frame) per
        piece; an element cut by the range gives several pieces with its
        id.
    """
    world2ego = np.linalg.inv(ego2global)
    box = (pc_range[0], pc_range[1], pc_range[3], pc_range[4])
    out = []
    for element in elements:
        points = element.points @ world2ego[:3, :3].T + world2ego[:3, 3]
        for piece in clip_polyline(points, box, MIN_PIECE):
            out.append((element.instance_id, element.label, piece))
    return out


def _write_png(path, array):
    if not cv2.imwrite(path, array):
        raise OSError(f'could not write {path}')


def neighbour_frames(timestamps, offsets) -> list:
    """Per frame and offset, the frame nearest to t + offset within the
    scene on that side (at least a quarter of the offset away), or
    None."""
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


def write_scene(root: str, split: str, scene: str, world, rig: CameraRig,
                ego2global: np.ndarray, timestamps: np.ndarray,
                settings: WorldSettings, seed: int) -> None:
    """Renders and writes one scene (images, 2D labels, frame infos, GT).

    Args:
        root (str): the data root.
        split (str): 'train', 'val' or 'test'.
        scene (str): the scene's name (token prefix).
        world (SceneWorld): the scene.
        rig (CameraRig): the cameras.
        ego2global (ndarray): (T, 4, 4) poses.
        timestamps (ndarray): (T,) seconds.
        settings (WorldSettings): perception range, label width, offsets.
        seed (int): noise seed of the scene.
    """
    final = osp.join(root, split, scene)
    partial = osp.join(root, split, f'.{scene}.partial')
    trash = osp.join(root, split, f'.{scene}.old')
    for leftover in (partial, trash):
        shutil.rmtree(leftover, ignore_errors=True)
    if max((e.instance_id for e in world.elements), default=0) >= 2**16:
        raise ValueError(f'scene {scene}: more than 65535 map elements; '
                         'instance masks are 16-bit PNGs')
    renderer = Renderer(world, rig)
    neighbours = neighbour_frames(timestamps, settings.neighbour_offsets)
    frames, gt = [], []
    for f, (pose, stamp) in enumerate(zip(ego2global, timestamps)):
        token = f'{scene}/{f:03d}'
        images, distances = renderer.render(pose, seed * 1000 + f)
        pieces = frame_elements(world.elements, pose, settings.pc_range)
        semantic, instance = project_labels(pieces, rig, distances,
                                            settings.label_width)
        folder = osp.join(partial, f'{f:03d}')
        os.makedirs(folder)
        cams = []
        for k, name in enumerate(rig.names):
            rel = osp.join(split, scene, f'{f:03d}', name)
            _write_png(osp.join(folder, f'{name}_semantic.png'), semantic[k])
            _write_png(osp.join(folder, f'{name}_instance.png'),
                       instance[k].astype(np.uint16))
            if not cv2.imwrite(osp.join(folder, f'{name}.jpg'),
                               images[k][..., ::-1],
                               [cv2.IMWRITE_JPEG_QUALITY, 92]):
                raise OSError(f'could not write an image in {folder}')
            cams.append(
                dict(name=name, image=f'{rel}.jpg',
                     semantic=f'{rel}_semantic.png',
                     instance=f'{rel}_instance.png',
                     width=int(rig.sizes[k, 0]), height=int(rig.sizes[k, 1]),
                     K=rig.K[k].tolist(), cam2ego=rig.cam2ego[k].tolist()))
        frames.append(
            dict(token=token, scene=scene, frame_index=f,
                 timestamp=float(stamp), ego2global=pose.tolist(), cams=cams,
                 neighbours={
                     k: None if v is None else f'{scene}/{v:03d}'
                     for k, v in neighbours[f].items()
                 }))
        gt.append(
            MapJSONSample(token, [p[1] for p in pieces],
                          [p[2] for p in pieces]))
    dump_map_json(
        osp.join(root, 'gt', 'parts', split, f'{scene}.json'), gt,
        meta=dict(source=f'synthetic scene {scene}'), with_scores=False)
    dump_json_atomic(dict(scene=scene, frames=frames),
                     osp.join(partial, 'frames.json'))
    # Swap in the new scene: an old one is renamed away first, so no crash
    # leaves a half-deleted scene under the final name.
    if osp.exists(final):
        os.replace(final, trash)
    os.replace(partial, final)
    shutil.rmtree(trash, ignore_errors=True)


def scene_done(root: str, split: str, scene: str) -> bool:
    """Whether a scene of a split was written completely (frames and GT
    part)."""
    return (osp.isfile(osp.join(root, split, scene, 'frames.json'))
            and osp.isfile(osp.join(root, 'gt', 'parts', split,
                                    f'{scene}.json')))


def assemble_split(root: str, split: str, scenes: Iterable[str],
                   meta: dict) -> None:
    """Joins finished scenes into ``infos/<split>.json`` and
    ``gt/<split>.json`` (both written atomically).

    Args:
        root (str): the data root.
        split (str): the split.
        scenes (Iterable[str]): scene names in order.
        meta (dict): settings recorded in both files.
    """
    frames, gt_samples = [], []
    for scene in scenes:
        with open(osp.join(root, split, scene, 'frames.json')) as f:
            frames += json.load(f)['frames']
        with open(osp.join(root, 'gt', 'parts', split, f'{scene}.json')) as f:
            gt_samples += json.load(f)['samples']
    dump_json_atomic(dict(meta=dict(meta, split=split), frames=frames),
                     osp.join(root, 'infos', f'{split}.json'))
    gt = dict(
        meta=dict(classes=list(MAP_CLASSES), frame='ego', dims=3,
                  source=f'{meta.get("source", "synthetic")} GT, {split}'),
        samples=gt_samples)
    dump_json_atomic(gt, osp.join(root, 'gt', f'{split}.json'))


def generate_split(root: str, split: str, scene_names: List[str],
                   make_scene: Callable, settings: WorldSettings,
                   meta: dict, progress: bool = True) -> None:
    """Generates the missing scenes of a split, then assembles the split.

    Args:
        root (str): the data root.
        split (str): the split.
        scene_names (list[str]): the scenes, in order.
        make_scene (callable): ``make_scene(index)`` -> (world, ego2global,
            timestamps, seed, rig) of scene ``index``.
        settings (WorldSettings): the world's settings.
        meta (dict): recorded in ``meta.json`` and the split's files.
        progress (bool): show a progress bar.
    """
    os.makedirs(osp.join(root, split), exist_ok=True)
    meta_path = osp.join(root, 'meta.json')
    if not osp.exists(meta_path):
        with atomic_write(meta_path) as f:
            json.dump(meta, f, indent=1)
    todo = [i for i, name in enumerate(scene_names)
            if not scene_done(root, split, name)]
    for i in tqdm(todo, desc=f'{split} scenes', disable=not progress,
                  unit='scene'):
        world, poses, stamps, seed, rig = make_scene(i)
        write_scene(root, split, scene_names[i], world, rig, poses, stamps,
                    settings, seed)
    assemble_split(root, split, scene_names, meta)
