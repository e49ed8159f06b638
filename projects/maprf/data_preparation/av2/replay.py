"""Argoverse 2 replay: the synthetic renderer on a real log's geometry.

A log's real vector map (lane markings from the lane segments' mark types,
pedestrian crossings, drivable areas) is painted on its real ground-height
surface and seen by its real ring cameras (or a rig from the config for
logs without calibration) along its real poses, read with the official
``av2`` devkit. No real images exist for the public sample logs; this gives
real road geometry and elevation.

The GT map elements are the converter's (:func:`.map_extractor.
log_map_elements`, so that a log replayed directly and the same log
written as a sensor log and converted give one answer): dividers the lane
boundaries that carry paint, ped crossings the outlines of the
overlap-merged crossing polygons, boundaries the outline of the drivable
area. Their heights come from the ground-height surface the images are
rendered on (not the map's own, which differ by a few centimetres), so
the 2D labels are exact projections of the GT; that is the one difference
from the converted sensor log. The converter of real AV2 data (after
MapTRv2) is :mod:`.converter`; its readers are shared. The data root
records ``ego_height``, the ego origin's height above the ground (the
median over the logs of :func:`.log_reader.ego_height`, about 0.33 m).
This module and :mod:`.replay_log` (the replay written as an Argoverse 2
sensor log) are the places where ``av2`` uses the synthetic world (its
renderer, raster and generator); the synthetic world never imports
``av2``.
"""
import os.path as osp
from dataclasses import dataclass
from pathlib import Path
from typing import List

import numpy as np
import shapely
from shapely.geometry import Polygon

from ...utils import check_path_name
from ..converters import (CameraRig, WorldElement, check_settings, load_rig,
                          record_meta, scale_rig)
from ..synthetic.create import GENERATOR
from ..synthetic.generator import generate_split
from ..synthetic.raster import paint_world
from ..synthetic.scene import VIEW_MARGIN, WorldSettings
from ..synthetic.world import MapDescription, Marking, SceneWorld
from .lane_drive import drive_poses
from .log_reader import (ego_height, read_ground_height, read_poses,
                         read_ring_rig, read_vector_map, resample_timestamps,
                         sensor_timestamps)
from .map_extractor import log_map_elements

__all__ = ['ReplayLog', 'replay_poses', 'load_av2_log', 'create_replay']

_MARKS = {
    'SOLID_WHITE': ('white', 'solid'),
    'DASHED_WHITE': ('white', 'dashed'),
    'SOLID_YELLOW': ('yellow', 'solid'),
    'DASHED_YELLOW': ('yellow', 'dashed'),
    'DOUBLE_SOLID_YELLOW': ('yellow', 'double'),
    'DOUBLE_SOLID_WHITE': ('white', 'double'),
    'DOUBLE_DASH_YELLOW': ('yellow', 'double'),
    'DOUBLE_DASH_WHITE': ('white', 'double'),
    'SOLID_DASH_YELLOW': ('yellow', 'double'),
    'DASH_SOLID_YELLOW': ('yellow', 'double'),
    'SOLID_DASH_WHITE': ('white', 'double'),
    'DASH_SOLID_WHITE': ('white', 'double'),
    'SOLID_BLUE': ('white', 'solid'),
}
_SAMPLE_RATE = 10.0  # Hz


@dataclass
class ReplayLog:
    """One Argoverse 2 log, ready to render.

    Attributes:
        world (SceneWorld): the painted map on the ground surface, city
            frame.
        ego2global (ndarray): (T, 4, 4) ego to city poses at 10 Hz,
            metres.
        timestamps_ns (ndarray): (T,) int64 the poses' times, nanoseconds.
        rig (CameraRig): the cameras at the image scale.
    """

    world: SceneWorld
    ego2global: np.ndarray
    timestamps_ns: np.ndarray
    rig: CameraRig

    @property
    def timestamps(self) -> np.ndarray:
        """(T,) seconds from the log's first frame."""
        return (self.timestamps_ns - self.timestamps_ns[0]) / 1e9


def _map_description(avm) -> MapDescription:
    """Areas and paint of a static map (what is rendered)."""
    markings = []
    for lane in avm.vector_lane_segments.values():
        for boundary, mark in ((lane.left_lane_boundary, lane.left_mark_type),
                               (lane.right_lane_boundary,
                                lane.right_mark_type)):
            style = _MARKS.get(mark.value if hasattr(mark, 'value') else
                               str(mark))
            if style is not None:
                markings.append(Marking(boundary.xyz[:, :2], *style))
    crossings = []
    for c in avm.vector_pedestrian_crossings.values():
        edge = c.edge1.xyz[-1, :2] - c.edge1.xyz[0, :2]
        edge = edge / max(np.linalg.norm(edge), 1e-9)
        crossings.append((c.polygon[:4, :2], np.array([-edge[1], edge[0]])))
    road = shapely.union_all([
        Polygon(area.xyz[:, :2]).buffer(0)
        for area in avm.vector_drivable_areas.values()
    ])
    sidewalk = road.buffer(3.0).difference(road)
    return MapDescription(road, sidewalk, markings, crossings,
                          curb_height=0.0)


def _rig_of_log(log: Path, fallback: str, image_scale: float):
    if not (log / 'calibration' / 'intrinsics.feather').is_file():
        return load_rig(fallback, image_scale)
    return scale_rig(read_ring_rig(str(log))[0], image_scale)


def replay_poses(log_dir: str, avm=None, ground=None):
    """The poses a replay of a log drives: the log's own
    (``city_SE3_egovehicle.feather``) at 10 Hz, or, for a log without
    poses, a drive through its map's lanes (:func:`.lane_drive.
    drive_poses`), its times starting at the log's first LiDAR sweep (or
    0).

    Args:
        log_dir (str): the log folder.
        avm (ArgoverseStaticMap, optional): its map, if already read.
        ground (callable, optional): its ground height, if already read.

    Returns:
        tuple: ``timestamps_ns`` (T,) int64 and ``ego2global`` (T, 4, 4)
        ego to city, metres.
    """
    log = Path(log_dir)
    if (log / 'city_SE3_egovehicle.feather').is_file():
        stamps, poses = read_poses(log_dir)
        picked = resample_timestamps(stamps, _SAMPLE_RATE)
        return picked, poses[np.searchsorted(stamps, picked)]
    if avm is None:
        avm = read_vector_map(log_dir)
    try:
        times, ego2global = drive_poses(
            avm, ground or read_ground_height(log_dir), rate=_SAMPLE_RATE)
    except ValueError as e:
        raise ValueError(f'{log}: no ego poses, and {e}') from None
    lidar = log / 'sensors' / 'lidar'
    start = sensor_timestamps(str(lidar), '.feather') if lidar.is_dir() \
        else np.zeros(0, np.int64)
    return times + (int(start[0]) if len(start) else 0), ego2global


def load_av2_log(log_dir: str, settings: WorldSettings,
                 seed: int = 0) -> ReplayLog:
    """A replay scene of one Argoverse 2 log.

    Args:
        log_dir (str): the log folder (``map/``, and
            ``city_SE3_egovehicle.feather`` or a drive through the map's
            lanes (:func:`replay_poses`), optionally ``calibration/``).
        settings (WorldSettings): rig (for logs without calibration),
            image scale, raster resolution.
        seed (int): texture seed.

    Returns:
        ReplayLog: the world (city frame), the poses at 10 Hz and the rig.
    """
    log = Path(log_dir)
    if not (log / 'map').exists():
        raise FileNotFoundError(f'{log}: not an Argoverse 2 log (missing '
                                'map)')
    avm = read_vector_map(log_dir)
    height_fn = read_ground_height(str(log))
    picked, ego2global = replay_poses(log_dir, avm, height_fn)
    description = _map_description(avm)
    lo = ego2global[:, :2, 3].min(0) - VIEW_MARGIN
    hi = ego2global[:, :2, 3].max(0) + VIEW_MARGIN
    rng = np.random.default_rng(seed)
    raster = paint_world(rng, description, height_fn,
                         (lo[0], lo[1], hi[0], hi[1]), settings.resolution)
    elements = [
        WorldElement(e.instance_id, e.label, np.column_stack(
            [e.points[:, :2], height_fn(e.points[:, 0], e.points[:, 1])]))
        for e in log_map_elements(avm)
    ]
    appearance = dict(gain=[1.0, 1.0, 1.0], sky_horizon=[0.78, 0.82, 0.88],
                      sky_zenith=[0.35, 0.52, 0.82], sun=[0.4, 0.3, 0.866])
    world = SceneWorld(raster, elements, np.zeros((0, 7)), np.zeros((0, 3)),
                       appearance)
    rig = _rig_of_log(log, settings.rig, settings.image_scale)
    return ReplayLog(world, ego2global, picked, rig)


def create_replay(root: str, logs: List[str], val_logs: int,
                  settings: WorldSettings) -> None:
    """Renders Argoverse 2 logs into a MapRF dataset (one scene per log).

    Args:
        root (str): the data root.
        logs (list[str]): log folders.
        val_logs (int): the last ``val_logs`` logs form the val split; the
            val split is empty if 0.
        settings (WorldSettings): image scale, fallback rig, resolution,
            label scale, width and annotator distance.
    """
    if not 0 <= val_logs <= len(logs):
        raise ValueError(f'--val-logs {val_logs} with {len(logs)} logs')
    names = [check_path_name(f'av2-{osp.basename(osp.normpath(log))}',
                             f'{log}: replay scene name (from the log id)')
             for log in logs]
    meta = dict(generator=GENERATOR + '-av2-replay',
                source='MapRF Argoverse 2 replay', logs=names,
                settings=dict(image_scale=settings.image_scale,
                              rig=settings.rig,
                              resolution=settings.resolution,
                              label_scale=settings.label_scale,
                              label_width=settings.label_width,
                              annotator_distance=settings.annotator_distance))
    check_settings(root, meta)
    splits = dict(train=list(range(len(logs) - val_logs)),
                  val=list(range(len(logs) - val_logs, len(logs))))
    for split, index in splits.items():

        def make_scene(i, index=index):
            replay = load_av2_log(logs[index[i]], settings, index[i])
            return (replay.world, replay.ego2global, replay.timestamps,
                    index[i], replay.rig)

        generate_split(root, split, [names[i] for i in index], make_scene,
                       settings, meta)
    heights = [ego_height(replay_poses(log)[1], read_ground_height(log))
               for log in logs]
    record_meta(root, ego_height=round(float(np.median(heights)), 4))
