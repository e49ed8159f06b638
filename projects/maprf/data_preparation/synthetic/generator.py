"""Writes rendered scenes (synthetic, or replayed Argoverse 2 logs) to a
data root, resumably, in the converters' layout
(:mod:`..converters.split_assembly`): each frame's rendered images
(``<camera>.jpg``, at the image scale), 2D labels (at ``label_scale``
times the images' size, of every element within the annotator's distance
of the camera, projected with the renderer's image-resolution distances
so hidden parts are not labelled; see
:mod:`..converters.label_projection`), info entry and GT (clipped to the
perception range).

A scene is written into ``<split>/.<scene>.partial/`` and renamed when
complete (:func:`..converters.scene_folder`), so an interrupted run leaves
no half-written scene; running again skips finished scenes and redoes the
rest.
"""
import os
import os.path as osp
from typing import Callable, List

import numpy as np
from tqdm import tqdm

from ...utils import check_path_name, share_items, wait_until
from ..converters import (CameraRig, assemble_split, check_instance_ids,
                          frame_elements, nearby_elements, neighbour_frames,
                          scale_rig, scene_done, scene_folder, write_frame,
                          write_jpeg, write_meta, write_scene_files)
from ...datasets.info_schema import frame_name
from .renderer import Renderer
from .scene import WorldSettings

__all__ = ['SPLIT_IDS', 'JPEG_QUALITY', 'write_scene', 'generate_split']

SPLIT_IDS = {'train': 0, 'val': 1, 'test': 2}
#: Quality of the rendered JPEGs.
JPEG_QUALITY = 92


def write_scene(root: str, split: str, scene: str, world, rig: CameraRig,
                ego2global: np.ndarray, timestamps: np.ndarray,
                settings: WorldSettings, seed: int) -> None:
    """Renders and writes one scene (images, 2D labels, frame infos, GT).

    Args:
        root (str): the data root.
        split (str): 'train', 'val' or 'test'.
        scene (str): the scene's name (token prefix).
        world (SceneWorld): the scene.
        rig (CameraRig): the cameras at the images' size.
        ego2global (ndarray): (T, 4, 4) poses, ego to world, metres.
        timestamps (ndarray): (T,) seconds.
        settings (WorldSettings): perception range, label scale, width and
            annotator distance, offsets.
        seed (int): noise seed of the scene.
    """
    check_instance_ids(world.elements, f'scene {scene}')
    renderer = Renderer(world, rig)
    label_rig = scale_rig(rig, settings.label_scale)
    neighbours = neighbour_frames(timestamps, settings.neighbour_offsets)
    with scene_folder(root, split, scene) as folder:
        frames, gt = [], []
        for f, (pose, stamp) in enumerate(zip(ego2global, timestamps)):
            images, distances = renderer.render(pose, seed * 1000 + f)
            entry, sample = write_frame(
                folder, split, scene, f, stamp, pose,
                frame_elements(world.elements, pose, settings.pc_range),
                neighbours[f],
                label_pieces=nearby_elements(world.elements, pose,
                                             settings.annotator_distance),
                rig=rig, label_rig=label_rig,
                label_width=settings.label_width,
                max_distance=settings.annotator_distance,
                distances=distances)
            for k, name in enumerate(rig.names):
                write_jpeg(osp.join(folder, frame_name(f), f'{name}.jpg'),
                           images[k], JPEG_QUALITY)
            frames.append(entry)
            gt.append(sample)
        write_scene_files(root, split, scene, folder, frames, gt,
                          f'synthetic scene {scene}')


def generate_split(root: str, split: str, scene_names: List[str],
                   make_scene: Callable, settings: WorldSettings,
                   meta: dict, progress: bool = True, rank: int = 0,
                   world_size: int = 1, poll_seconds: float = 2.0,
                   workers: int = 1) -> None:
    """Generates the missing scenes of a split, then assembles the split.

    Shared by the processes of a run without a barrier: process ``rank``
    of ``world_size`` makes the missing scenes whose index modulo
    ``world_size`` is ``rank``; rank 0
    then waits for the others' scenes and assembles the split, the others
    wait for the assembled info file. A single process (``world_size``
    1) shares the missing scenes with ``workers`` forked ones (at most
    one a scene; :func:`share_items`).

    Args:
        root (str): the data root.
        split (str): the split.
        scene_names (list[str]): the scenes, in order (each a safe file
            name, :func:`check_path_name`).
        make_scene (callable): ``make_scene(index)`` -> (world, ego2global,
            timestamps, seed, rig) of scene ``index``.
        settings (WorldSettings): the world's settings.
        meta (dict): recorded in ``meta.json`` and the split's files.
        progress (bool): show a progress bar.
        rank (int): this process's rank.
        world_size (int): the processes sharing the work.
        poll_seconds (float): seconds between looks for others' work.
        workers (int): processes of a single process's generation.
    """
    check_path_name(split, 'split name')
    for name in scene_names:
        check_path_name(name, f'scene name of split {split}')
    os.makedirs(osp.join(root, split), exist_ok=True)
    write_meta(root, meta)
    todo = [i for i, name in enumerate(scene_names)
            if not scene_done(root, split, name)]

    def make(mine: List[int], show: bool) -> None:
        for i in tqdm(mine, desc=f'{split} scenes', unit='scene',
                      disable=not show):
            world, poses, stamps, seed, rig = make_scene(i)
            write_scene(root, split, scene_names[i], world, rig, poses,
                        stamps, settings, seed)

    if world_size > 1:  # by scene index
        make([i for i in todo if i % world_size == rank], progress)
    else:  # the missing scenes, among at most as many processes
        share_items(lambda mine, k: make(mine, progress and k == 0), todo,
                    workers)
    if rank == 0:
        wait_until(lambda: all(scene_done(root, split, scene_names[i])
                               for i in todo),
                   f'the other processes\' scenes of split {split}',
                   poll_seconds)
        assemble_split(root, split, scene_names, meta)
    else:
        info = osp.join(root, 'infos', f'{split}.json')
        wait_until(lambda: osp.isfile(info),
                   f'rank 0 to assemble split {split}', poll_seconds)
