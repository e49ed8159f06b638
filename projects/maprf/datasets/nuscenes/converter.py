"""Converts nuScenes scenes into a MapRF data root, resumably.

Files (the layout of the synthetic generator and the Argoverse 2
converter, one folder per scene)::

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
vertices, with heights from the frame's LiDAR (:mod:`.lidar_heights`).
2D labels: those elements projected into the 6 cameras, without
occlusion. A scene is written into ``<split>/.<scene>.partial/`` and
renamed when complete; a split's info and GT files are written
(atomically) once all its scenes are done.
"""
import json
import os.path as osp
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from tqdm import tqdm

from ...structures import densify_polyline, dump_map_json
from ...structures.map_json import MapJSONSample
from ...utils import dump_json_atomic
from ..av2.images import place_image
from ..scene_writer import (check_common_settings, frame_info, scene_folder,
                            write_frame_labels)
from ..synthetic.create import check_settings
from ..synthetic.generator import (assemble_split, frame_elements,
                                   neighbour_frames, scene_done)
from ..synthetic.rigs import CameraRig, scale_rig
from .lidar_heights import SOURCES, GroundHeights, sweep_points
from .map_expansion import (load_map_expansion, scene_map_elements,
                            scene_region)
from .scenes import NuScenesScene, read_scene
from .splits import find_scenes
from .tables import read_tables

__all__ = ['NuScenesSettings', 'frame_pieces', 'write_scene',
           'convert_nuscenes']

GENERATOR = 'maprf-nuscenes-1'
#: Extra border of the LiDAR returns kept around the range, metres.
LIDAR_MARGIN = 2.0


@dataclass
class NuScenesSettings:
    """Settings of a nuScenes conversion (recorded in ``meta.json``).

    Attributes:
        pc_range (tuple): x_min, y_min, z_min, x_max, y_max, z_max of the
            perception range, ego frame, metres (GT is clipped in XY).
        image_scale (float): image size relative to the cameras' full
            resolution (1600 x 900).
        label_width (int): width of the 2D label lines, pixels.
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


def frame_pieces(elements, frame, settings: NuScenesSettings):
    """One frame's GT pieces with LiDAR heights.

    Args:
        elements (list[WorldElement]): the scene's elements, global frame.
        frame (NuScenesFrame): the frame.
        settings (NuScenesSettings): range, spacing and height settings.

    Returns:
        tuple: ``pieces`` (list of (instance id, class id, points (V, 3)
        ego frame, metres)) and ``sources`` (4,) how many vertices got
        their height from each of :data:`.lidar_heights.SOURCES`.
    """
    r = settings.pc_range
    box = (r[0] - LIDAR_MARGIN, r[1] - LIDAR_MARGIN, r[3] + LIDAR_MARGIN,
           r[4] + LIDAR_MARGIN)
    ground = GroundHeights(sweep_points(frame.sweeps, box),
                           settings.height_radius,
                           settings.height_percentile)
    pieces, sources = [], np.zeros(len(SOURCES), np.int64)
    for instance_id, label, points in frame_elements(
            elements, frame.ego2global, settings.pc_range):
        points, source = ground.polyline(
            densify_polyline(points, settings.vertex_spacing))
        pieces.append((instance_id, label, points))
        sources += np.bincount(source, minlength=len(SOURCES))
    return pieces, sources


def _write_frames(folder, split, scene: NuScenesScene, rig: CameraRig,
                  elements, settings: NuScenesSettings):
    """Labels (and images) of every frame under ``folder``; returns the
    frame infos, GT samples and height sources."""
    stamps = np.array([f.timestamp for f in scene.frames])
    neighbours = neighbour_frames(stamps, settings.neighbour_offsets)
    infos, gt = [], []
    sources = np.zeros(len(SOURCES), np.int64)
    for f, frame in enumerate(scene.frames):
        pieces, counts = frame_pieces(elements, frame, settings)
        sources += counts
        frame_rig = CameraRig(rig.names, rig.sizes, rig.K, frame.cam2ego)
        cams = write_frame_labels(folder, osp.join(split, scene.name),
                                  f'{f:03d}', pieces, frame_rig,
                                  settings.label_width)
        if settings.images:
            for k, name in enumerate(rig.names):
                place_image(frame.images[k],
                            osp.join(folder, f'{f:03d}', f'{name}.jpg'),
                            scene.rig.sizes[k], rig.sizes[k],
                            scene.rig.K[k], np.zeros(3))
        infos.append(frame_info(scene.name, f, stamps[f], frame.ego2global,
                                cams, neighbours[f]))
        gt.append(MapJSONSample(infos[-1]['token'], [p[1] for p in pieces],
                                [p[2] for p in pieces]))
    return infos, gt, sources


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
    if len(elements) >= 2**16:
        raise ValueError(f'scene {scene.name}: more than 65535 map '
                         'elements; instance masks are 16-bit PNGs')
    rig = scale_rig(scene.rig, settings.image_scale)
    with scene_folder(out, split, scene.name) as folder:
        infos, gt, sources = _write_frames(folder, split, scene, rig,
                                           elements, settings)
        dump_map_json(
            osp.join(out, 'gt', 'parts', split, f'{scene.name}.json'), gt,
            meta=dict(source=f'nuScenes {scene.name}'), with_scores=False)
        dump_json_atomic(
            dict(scene=scene.name, frames=infos, location=scene.location,
                 sample_tokens=[f.sample_token for f in scene.frames],
                 height_sources=dict(zip(SOURCES, sources.tolist()))),
            osp.join(folder, 'frames.json'))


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
                                  settings.pc_range)
            elements = scene_map_elements(maps.get(scene.location), region)
            if not osp.exists(osp.join(out, 'meta.json')):
                dump_json_atomic(meta, osp.join(out, 'meta.json'), indent=1)
            write_scene(out, split, scene, elements, settings)
        assemble_split(out, split, names, meta)
        summary[split] = dict(_summary(out, split, names),
                              missing=missing[split])
    return summary


def _summary(out, split, names):
    """Scenes, frames and height sources of a finished split."""
    frames, sources = 0, dict.fromkeys(SOURCES, 0)
    for name in names:
        with open(osp.join(out, split, name, 'frames.json')) as f:
            info = json.load(f)
        frames += len(info['frames'])
        for key, count in info.get('height_sources', {}).items():
            sources[key] = sources.get(key, 0) + count
    return dict(scenes=len(names), frames=frames, height_sources=sources)
