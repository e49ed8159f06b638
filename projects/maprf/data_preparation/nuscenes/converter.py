"""Converts nuScenes scenes into a MapRF data root, resumably.

Files (the converters' layout, :mod:`..converters.split_assembly`, one
folder per scene)::

    meta.json                          converter, release and settings
    infos/<split>.json                 frames (BaseMapDataset's info format)
    gt/<split>.json                    GT map (map JSON; evaluators only)
    gt/parts/<split>/<scene>.json      GT of one scene, for resuming
    <split>/<scene>/frames.json        a finished scene's frames, its
        location, the nuScenes sample tokens and the height sources
    <split>/<scene>/<frame>/<camera>.jpg (link or re-encoded; absent
        without images), <camera>_semantic.png (uint8),
        <camera>_instance.png (uint16)

Tokens are ``<scene>/<frame>`` (frame: 3-digit index of the sample in the
scene), timestamps seconds (the LiDAR keyframe's microseconds / 1e6). GT:
the scene's map elements (:mod:`.map_expansion`) in each frame's ego
frame, clipped to the perception range in XY (pieces under 0.5 m dropped,
as for Argoverse 2), densified to at most ``vertex_spacing`` between
vertices, with heights from the frame's LiDAR (:mod:`.lidar_heights`, one
ground model per frame from the returns within the annotator's distance).
2D labels: the scene's map elements within the annotator's distance of
each camera (default 60 m, whatever the perception range), with heights
alike, projected into the 6 cameras at the label scale (default 1: 1600 x
900, whatever the image scale), without occlusion. A scene is written into
``<split>/.<scene>.partial/`` and renamed when complete; a split's info
and GT files are written (atomically) once all its scenes are done.
``meta.json`` records ``ego_height``, the ego origin's height above the
LiDAR's ground plane (minus its height at the origin; the median over the
frames of a scene, then over the run's scenes), where a plane was fitted.
"""
import os.path as osp
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from tqdm import tqdm

from ...structures import densify_polyline
from ..converters import (CAMERA_REACH, CameraRig, assemble_split,
                          check_common_settings, check_instance_ids,
                          check_settings, frame_elements, nearby_elements,
                          neighbour_frames, place_image, read_scene_frames,
                          record_meta, scale_rig, scene_done, scene_folder,
                          write_frame, write_meta, write_scene_files)
from ...datasets.info_schema import frame_name
from .lidar_heights import SOURCES, GroundHeights, sweep_points
from .map_expansion import (load_map_expansion, scene_map_elements,
                            scene_region)
from .scenes import NuScenesScene, read_scene
from .splits import find_scenes
from .tables import read_tables

__all__ = ['NuScenesSettings', 'FramePieces', 'frame_pieces', 'write_scene',
           'convert_nuscenes']

GENERATOR = 'maprf-nuscenes-1'


@dataclass
class NuScenesSettings:
    """Settings of a nuScenes conversion (recorded in ``meta.json``).

    Attributes:
        pc_range (tuple): x_min, y_min, z_min, x_max, y_max, z_max of the
            perception range, ego frame, metres (GT is clipped in XY).
        image_scale (float): image size relative to the cameras' full
            resolution (1600 x 900).
        label_width (int): width of the 2D label lines, label pixels.
        images (bool): link or write the camera images (False: the info
            names where they would be; no image file is read).
        lidar_sweeps (int): LiDAR sweeps per frame for the heights (the
            keyframe's and earlier ones, 20 Hz).
        vertex_spacing (float): GT vertices at most this far apart (the
            map's are up to tens of metres apart), metres.
        height_radius (float): ground returns this close to a vertex give
            its height, metres.
        height_percentile (float): the vertex height is this percentile
            of those returns' heights.
        neighbour_offsets (tuple): auxiliary frame offsets, seconds.
        label_scale (float): 2D label size relative to the cameras' full
            resolution (1: native).
        annotator_distance (float): the 2D labels show the map elements
            within this distance of the camera, metres.
    """

    pc_range: tuple = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    image_scale: float = 1.0
    label_width: int = 2
    images: bool = True
    lidar_sweeps: int = 5
    vertex_spacing: float = 1.0
    height_radius: float = 1.0
    height_percentile: float = 20.0
    neighbour_offsets: tuple = (-2.0, 2.0)
    label_scale: float = 1.0
    annotator_distance: float = 60.0

    def __post_init__(self):
        check_common_settings(self)
        if self.lidar_sweeps < 1:
            raise ValueError(f'lidar_sweeps must be >= 1, got '
                             f'{self.lidar_sweeps}')
        if self.vertex_spacing <= 0 or self.height_radius <= 0:
            raise ValueError('vertex_spacing and height_radius must be > 0')
        if not 0 <= self.height_percentile <= 100:
            raise ValueError(f'height_percentile must be in [0, 100], got '
                             f'{self.height_percentile}')


@dataclass
class FramePieces:
    """One frame's map element pieces with LiDAR heights.

    Attributes:
        gt (list): (instance id, class id, points (V, 3) ego frame,
            metres) per GT piece, clipped to the perception range.
        labels (list): the same for the pieces the 2D labels are drawn
            from (within the annotator's reach, :func:`nearby_elements`).
        sources (ndarray): (4,) how many GT vertices got their height from
            each of :data:`.lidar_heights.SOURCES`.
        ego_height (float, optional): the ego origin's height above the
            ground plane, metres (None without a plane).
    """

    gt: list
    labels: list
    sources: np.ndarray
    ego_height: Optional[float]


def frame_pieces(elements, frame, settings: NuScenesSettings) -> FramePieces:
    """One frame's GT and label pieces with LiDAR heights (one ground
    model from the returns within the annotator's reach).

    Args:
        elements (list[WorldElement]): the scene's elements, global frame.
        frame (NuScenesFrame): the frame.
        settings (NuScenesSettings): range, distance, spacing and height
            settings.

    Returns:
        FramePieces
    """
    reach = settings.annotator_distance + CAMERA_REACH
    ground = GroundHeights(sweep_points(frame.sweeps,
                                        (-reach, -reach, reach, reach)),
                           settings.height_radius,
                           settings.height_percentile)
    out = []
    for pieces in (frame_elements(elements, frame.ego2global,
                                  settings.pc_range),
                   nearby_elements(elements, frame.ego2global,
                                   settings.annotator_distance)):
        sources = np.zeros(len(SOURCES), np.int64)
        lifted = []
        for instance_id, label, points in pieces:
            points, source = ground.polyline(
                densify_polyline(points, settings.vertex_spacing))
            lifted.append((instance_id, label, points))
            sources += np.bincount(source, minlength=len(SOURCES))
        out.append((lifted, sources))
    height = (None if ground.plane is None else
              -float(ground.plane_z(np.zeros((1, 2)))[0]))
    return FramePieces(out[0][0], out[1][0], out[0][1], height)


def _write_frames(folder, split, scene: NuScenesScene, rig: CameraRig,
                  label_rig: CameraRig, elements,
                  settings: NuScenesSettings):
    """Labels (and images) of every frame under ``folder``; returns the
    frame infos, GT samples, height sources and the frames' ego heights
    (where a ground plane was fitted)."""
    stamps = np.array([f.timestamp for f in scene.frames])
    neighbours = neighbour_frames(stamps, settings.neighbour_offsets)
    infos, gt, heights = [], [], []
    sources = np.zeros(len(SOURCES), np.int64)
    for f, frame in enumerate(scene.frames):
        pieces = frame_pieces(elements, frame, settings)
        sources += pieces.sources
        if pieces.ego_height is not None:
            heights.append(pieces.ego_height)
        entry, sample = write_frame(
            folder, split, scene.name, f, stamps[f], frame.ego2global,
            pieces.gt, neighbours[f], label_pieces=pieces.labels,
            rig=CameraRig(rig.names, rig.sizes, rig.K, frame.cam2ego),
            label_rig=CameraRig(label_rig.names, label_rig.sizes,
                                label_rig.K, frame.cam2ego),
            label_width=settings.label_width,
            max_distance=settings.annotator_distance)
        if settings.images:
            for k, name in enumerate(rig.names):
                place_image(frame.images[k],
                            osp.join(folder, frame_name(f), f'{name}.jpg'),
                            scene.rig.sizes[k], rig.sizes[k],
                            scene.rig.K[k], np.zeros(3))
        infos.append(entry)
        gt.append(sample)
    return infos, gt, sources, heights


def write_scene(out: str, split: str, scene: NuScenesScene, elements,
                settings: NuScenesSettings) -> None:
    """Writes one converted scene (labels, images, frame infos, GT part);
    nothing of it stays behind if this fails.

    Args:
        out (str): the data root.
        split (str): the split the scene belongs to.
        scene (NuScenesScene): the read scene.
        elements (list[WorldElement]): its map elements, global frame.
        settings (NuScenesSettings): the conversion settings.
    """
    check_instance_ids(elements, f'scene {scene.name}')
    rig = scale_rig(scene.rig, settings.image_scale)
    label_rig = scale_rig(scene.rig, settings.label_scale)
    with scene_folder(out, split, scene.name) as folder:
        infos, gt, sources, heights = _write_frames(
            folder, split, scene, rig, label_rig, elements, settings)
        write_scene_files(
            out, split, scene.name, folder, infos, gt,
            f'nuScenes {scene.name}',
            dict(location=scene.location,
                 sample_tokens=[f.sample_token for f in scene.frames],
                 height_sources=dict(zip(SOURCES, sources.tolist())),
                 ego_height=(float(np.median(heights)) if heights
                             else None)))


def _seen_box(settings: NuScenesSettings) -> tuple:
    """A range (x_min, y_min, z_min, x_max, y_max, z_max, ego frame,
    metres) that holds both the perception range and what the annotator
    labels (the square within its distance of every camera)."""
    reach = settings.annotator_distance + CAMERA_REACH
    r = settings.pc_range
    return (min(r[0], -reach), min(r[1], -reach), r[2], max(r[3], reach),
            max(r[4], reach), r[5])


class _Maps:
    """The map expansions, read on first use, one location at a time
    (each is hundreds of MB)."""

    def __init__(self, root):
        self.root, self.location, self.expansion = root, None, None

    def get(self, location):
        if location != self.location:
            self.expansion = None
            self.expansion = load_map_expansion(self.root, location)
            self.location = location
        return self.expansion


def convert_nuscenes(root: str, version: str, out: str,
                     settings: NuScenesSettings,
                     split_file: Optional[str] = None, splits=None,
                     progress: bool = True) -> dict:
    """Converts (or finishes converting) a nuScenes release.

    Args:
        root (str): the dataset root (``ROOT/<version>/*.json``,
            ``ROOT/samples``, ``ROOT/sweeps``, ``ROOT/maps/expansion``).
        version (str): ``'v1.0-trainval'``, ``'v1.0-mini'`` or
            ``'v1.0-test'``.
        out (str): the data root to write.
        settings (NuScenesSettings): the conversion settings.
        split_file (str, optional): scene name -> split JSON (see
            :mod:`.splits`); None: the devkit's split.
        splits (Sequence[str], optional): convert only these splits.
        progress (bool): show a progress bar.

    Returns:
        dict: per split the number of scenes, frames and listed scenes the
        tables lack (``missing``), and the vertices' height sources.
    """
    if not osp.isdir(root):
        raise FileNotFoundError(f'nuScenes root not found: {root}')
    tables = read_tables(root, version)
    scenes, missing = find_scenes(list(tables.scenes), version, split_file,
                                  splits)
    meta = dict(generator=GENERATOR, source=f'nuScenes {version}',
                version=version, settings=asdict(settings))
    check_settings(out, meta)
    maps = _Maps(root)
    summary = {}
    for split, names in scenes.items():
        todo = [n for n in names if not scene_done(out, split, n)]
        todo.sort(key=lambda n: (tables.logs.get(tables.scenes[n][
            'log_token'], {}).get('location', ''), n))
        for name in tqdm(todo, desc=f'{split} scenes', unit='scene',
                         disable=not progress):
            scene = read_scene(tables, name, settings.images,
                               settings.lidar_sweeps)
            region = scene_region(np.stack([f.ego2global
                                            for f in scene.frames]),
                                  _seen_box(settings))
            elements = scene_map_elements(maps.get(scene.location), region)
            write_meta(out, meta)
            write_scene(out, split, scene, elements, settings)
        assemble_split(out, split, names, meta)
        summary[split] = dict(_summary(out, split, names),
                              missing=missing[split])
    heights = [h for counts in summary.values()
               for h in counts.pop('ego_heights')]
    if heights:
        record_meta(out, ego_height=round(float(np.median(heights)), 4))
    return summary


def _summary(out, split, names):
    """Scenes, frames and height sources of a finished split, and the
    scenes' ego heights (where one was measured)."""
    frames, sources = 0, dict.fromkeys(SOURCES, 0)
    heights = []
    for name in names:
        info = read_scene_frames(out, split, name)
        frames += len(info['frames'])
        for key, count in info.get('height_sources', {}).items():
            sources[key] = sources.get(key, 0) + count
        if info.get('ego_height') is not None:
            heights.append(info['ego_height'])
    return dict(scenes=len(names), frames=frames, height_sources=sources,
                ego_heights=heights)
