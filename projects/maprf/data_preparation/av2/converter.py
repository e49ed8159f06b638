"""Converts Argoverse 2 sensor logs into a MapRF data root, resumably.

Files (the converters' layout, :mod:`..converters.split_assembly`, one
scene per log)::

    meta.json                         converter and settings
    infos/<split>.json                frames (BaseMapDataset's info format)
    gt/<split>.json                   GT map (map JSON; evaluators only)
    gt/parts/<split>/<log_id>.json    GT of one log, for resuming
    <split>/<log_id>/frames.json      a finished log's frames
    <split>/<log_id>/<frame>/<camera>.jpg (link or re-encoded; absent
        without images), <camera>_semantic.png (uint8),
        <camera>_instance.png (uint16)

Tokens are ``<log_id>/<frame>`` (frame: 3-digit index among the kept
frames), timestamps seconds (the sensor's nanoseconds / 1e9). GT: the
log's map elements (:mod:`.map_extractor`) in each frame's ego frame,
clipped to the perception range in XY (pieces under 0.5 m dropped; z is
not clipped). 2D labels: the log's map elements within the annotator's
distance of each camera (default 60 m, whatever the perception range)
projected into it (:mod:`..converters.label_projection`) at the label
scale (default 1: the camera's full resolution, whatever the image
scale; above 1 for logs whose full resolution is coarse, such as the
replay written as a sensor log at its render size), hidden where the
log's ground surface is nearer along the pixel ray (a crest, the far side
of a dip: the ground raster ray cast on a grid of ``occlusion_width``
pixels per camera, :mod:`..converters.ground_occlusion`), not by buildings
or vehicles, and with the pinhole model (the lens distortion is ignored unless
the images are undistorted). A log is written into
``<split>/.<log_id>.partial/`` and renamed when complete; the split's
info and GT files are written (atomically) once all its logs are done.
``meta.json`` records ``ego_height``, the ego origin's height above the
ground (the median of the logs', about 0.33 m), over the logs of the
latest run, and ``ego_height_source``: each log's comes from its own
LiDAR sweeps (:func:`.log_reader.lidar_ego_height`: 'lidar'), never from
the HD map, but in a log without LiDAR returns (a replay written as a
sensor log: 'map', :func:`.log_reader.ego_height`).
"""
import os.path as osp
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from tqdm import tqdm

from ..converters import (CameraRig, assemble_split, check_common_settings,
                          check_instance_ids, check_settings, frame_elements,
                          ground_distances, nearby_elements,
                          neighbour_frames, occlusion_rig, place_image,
                          read_scene_frames, record_meta, scale_rig,
                          scene_done, scene_folder, write_frame, write_meta,
                          write_scene_files)
from ...datasets.info_schema import frame_name
from .frames import AV2Log, read_log
from .splits import find_logs

__all__ = ['AV2Settings', 'write_log', 'convert_av2']

GENERATOR = 'maprf-av2-1'


@dataclass
class AV2Settings:
    """Settings of an Argoverse 2 conversion (recorded in ``meta.json``).

    Attributes:
        pc_range (tuple): x_min, y_min, z_min, x_max, y_max, z_max of the
            perception range, ego frame, metres (GT is clipped in XY).
        image_scale (float): image size relative to the cameras' full
            resolution (2048 x 1550; the front centre camera is portrait).
        label_width (int): width of the 2D label lines, label pixels.
        images (bool): link or write the camera images (False: the info
            names where they would be; no image file is read).
        undistort (bool): remove the lens distortion from the images.
        frames_from (str): 'lidar' (sweep timestamps) or 'poses' (10 Hz).
        frame_stride (int): keep every n-th frame.
        max_frames (int, optional): at most this many frames per log.
        max_camera_offset (float): largest camera to frame time offset,
            seconds.
        neighbour_offsets (tuple): auxiliary frame offsets, seconds.
        label_scale (float): 2D label size relative to the cameras' full
            resolution (1: native; above 1 for a coarse log such as the
            replay's sensor-log layout, drawn there at 3).
        occlusion_width (int): the ground's distances, which hide labels
            behind crests, are ray cast on a grid of this many pixels along
            each camera's longer side; 0: nothing hides a label.
        annotator_distance (float): the 2D labels show the map elements
            within this distance of the camera, metres.
    """

    pc_range: tuple = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    image_scale: float = 1.0
    label_width: int = 2
    images: bool = True
    undistort: bool = False
    frames_from: str = 'lidar'
    frame_stride: int = 1
    max_frames: Optional[int] = None
    max_camera_offset: float = 0.025
    neighbour_offsets: tuple = (-2.0, 2.0)
    label_scale: float = 1.0
    occlusion_width: int = 128
    annotator_distance: float = 60.0

    def __post_init__(self):
        check_common_settings(self)
        if self.occlusion_width < 0:
            raise ValueError(f'occlusion_width must be >= 0, got '
                             f'{self.occlusion_width}')
        if self.undistort and not self.images:
            raise ValueError('undistort needs the images')


def _write_frames(folder, split, log: AV2Log, rig: CameraRig,
                  label_rig: CameraRig, settings: AV2Settings):
    """Writes labels (and images) of every frame under ``folder``; returns
    the frame infos and GT samples."""
    stamps = np.array([f.timestamp_ns for f in log.frames]) / 1e9
    neighbours = neighbour_frames(stamps, settings.neighbour_offsets)
    grid = occlusion_rig(log.rig, settings.occlusion_width)
    infos, gt = [], []
    for f, frame in enumerate(log.frames):
        distances = None
        if grid is not None and log.ground is not None:
            distances = ground_distances(
                log.ground, CameraRig(grid.names, grid.sizes, grid.K,
                                      frame.cam2ego), frame.ego2global)
        entry, sample = write_frame(
            folder, split, log.log_id, f, stamps[f], frame.ego2global,
            frame_elements(log.elements, frame.ego2global,
                           settings.pc_range), neighbours[f],
            label_pieces=nearby_elements(log.elements, frame.ego2global,
                                         settings.annotator_distance),
            rig=CameraRig(rig.names, rig.sizes, rig.K, frame.cam2ego),
            label_rig=CameraRig(label_rig.names, label_rig.sizes,
                                label_rig.K, frame.cam2ego),
            label_width=settings.label_width,
            max_distance=settings.annotator_distance, distances=distances)
        if settings.images:
            for k, name in enumerate(rig.names):
                place_image(frame.images[k],
                            osp.join(folder, frame_name(f), f'{name}.jpg'),
                            log.rig.sizes[k], rig.sizes[k], log.rig.K[k],
                            log.distortion[k], settings.undistort)
        infos.append(entry)
        gt.append(sample)
    return infos, gt


def write_log(out: str, split: str, log: AV2Log,
              settings: AV2Settings) -> None:
    """Writes one converted log (labels, images, frame infos, GT part);
    nothing of it stays behind if this fails.

    Args:
        out (str): the data root.
        split (str): the split the log belongs to.
        log (AV2Log): the read log.
        settings (AV2Settings): the conversion settings.
    """
    check_instance_ids(log.elements, f'log {log.log_id}')
    rig = scale_rig(log.rig, settings.image_scale)
    label_rig = scale_rig(log.rig, settings.label_scale)
    with scene_folder(out, split, log.log_id) as folder:
        infos, gt = _write_frames(folder, split, log, rig, label_rig,
                                  settings)
        write_scene_files(out, split, log.log_id, folder, infos, gt,
                          f'Argoverse 2 log {log.log_id}',
                          dict(discarded=log.discarded,
                               ego_height=log.ego_height,
                               ego_height_source=log.ego_height_source))


def convert_av2(root: str, out: str, settings: AV2Settings,
                split_file: Optional[str] = None, splits=None,
                progress: bool = True) -> dict:
    """Converts (or finishes converting) Argoverse 2 logs.

    Args:
        root (str): the dataset root, ``ROOT/{train,val,test}/<log_id>``.
        out (str): the data root to write.
        settings (AV2Settings): the conversion settings.
        split_file (str, optional): log id -> split JSON (see
            :mod:`.splits`); None: the original split.
        splits (Sequence[str], optional): convert only these splits.
        progress (bool): show a progress bar.

    Returns:
        dict: per split the number of logs, frames and discarded frames.
    """
    logs = find_logs(root, split_file, splits)
    meta = dict(generator=GENERATOR, source='Argoverse 2',
                settings=asdict(settings))
    check_settings(out, meta)
    summary = {}
    for split, entries in logs.items():
        todo = [(i, d) for i, d in entries
                if not scene_done(out, split, i)]
        for log_id, log_dir in tqdm(todo, desc=f'{split} logs', unit='log',
                                    disable=not progress):
            log = read_log(log_dir, settings.images, settings.frames_from,
                           settings.frame_stride, settings.max_frames,
                           settings.max_camera_offset)
            write_meta(out, meta)
            write_log(out, split, log, settings)
        names = [i for i, _ in entries]
        assemble_split(out, split, names, meta)
        summary[split] = _summary(out, split, names)
    heights = [h for counts in summary.values()
               for h in counts.pop('ego_heights')]
    sources = sorted({s for counts in summary.values()
                      for s in counts.pop('ego_height_sources')})
    record_meta(out, ego_height=round(float(np.median(heights)), 4),
                ego_height_source='+'.join(sources))
    return summary


def _summary(out, split, names):
    """Logs, frames and discarded frames of a finished split, and the
    logs' ego heights."""
    frames = discarded = 0
    heights, sources = [], []
    for name in names:
        info = read_scene_frames(out, split, name)
        frames += len(info['frames'])
        discarded += info.get('discarded', 0)
        heights.append(info['ego_height'])
        sources.append(info.get('ego_height_source', 'map'))
    return dict(logs=len(names), frames=frames, discarded=discarded,
                ego_heights=heights, ego_height_sources=sources)
