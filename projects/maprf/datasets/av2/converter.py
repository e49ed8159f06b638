"""Converts Argoverse 2 sensor logs into a MapRF data root, resumably.

Files (the layout of the synthetic generator, one scene per log)::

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
not clipped). 2D labels: those elements projected into every camera with
the synthetic world's rasteriser, without occlusion (a label behind a
building or vehicle is still drawn) and with the pinhole model (the lens
distortion is ignored unless the images are undistorted). A log is
written into ``<split>/.<log_id>.partial/`` and renamed when complete;
the split's info and GT files are written (atomically) once all its logs
are done.
"""
import json
import os.path as osp
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from tqdm import tqdm

from ...structures import dump_map_json
from ...structures.map_json import MapJSONSample
from ...utils import dump_json_atomic
from ..scene_writer import (check_common_settings, frame_info, scene_folder,
                            write_frame_labels)
from ..synthetic.create import check_settings
from ..synthetic.generator import (assemble_split, frame_elements,
                                   neighbour_frames, scene_done)
from ..synthetic.rigs import CameraRig, scale_rig
from .frames import AV2Log, read_log
from .images import place_image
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
        label_width (int): width of the 2D label lines, pixels.
        images (bool): link or write the camera images (False: the info
            names where they would be; no image file is read).
        undistort (bool): remove the lens distortion from the images.
        frames_from (str): 'lidar' (sweep timestamps) or 'poses' (10 Hz).
        frame_stride (int): keep every n-th frame.
        max_frames (int, optional): at most this many frames per log.
        max_camera_offset (float): largest camera to frame time offset,
            seconds.
        neighbour_offsets (tuple): auxiliary frame offsets, seconds.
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

    def __post_init__(self):
        check_common_settings(self)
        if self.undistort and not self.images:
            raise ValueError('undistort needs the images')


def _write_frames(folder, split, log: AV2Log, rig: CameraRig,
                  settings: AV2Settings):
    """Writes labels (and images) of every frame under ``folder``; returns
    the frame infos and GT samples."""
    stamps = np.array([f.timestamp_ns for f in log.frames]) / 1e9
    neighbours = neighbour_frames(stamps, settings.neighbour_offsets)
    infos, gt = [], []
    for f, frame in enumerate(log.frames):
        pieces = frame_elements(log.elements, frame.ego2global,
                                settings.pc_range)
        frame_rig = CameraRig(rig.names, rig.sizes, rig.K, frame.cam2ego)
        cams = write_frame_labels(folder, osp.join(split, log.log_id),
                                  f'{f:03d}', pieces, frame_rig,
                                  settings.label_width)
        if settings.images:
            for k, name in enumerate(rig.names):
                place_image(frame.images[k],
                            osp.join(folder, f'{f:03d}', f'{name}.jpg'),
                            log.rig.sizes[k], rig.sizes[k], log.rig.K[k],
                            log.distortion[k], settings.undistort)
        infos.append(frame_info(log.log_id, f, stamps[f], frame.ego2global,
                                cams, neighbours[f]))
        gt.append(MapJSONSample(infos[-1]['token'], [p[1] for p in pieces],
                                [p[2] for p in pieces]))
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
    if len(log.elements) >= 2**16:
        raise ValueError(f'log {log.log_id}: more than 65535 map elements; '
                         'instance masks are 16-bit PNGs')
    rig = scale_rig(log.rig, settings.image_scale)
    with scene_folder(out, split, log.log_id) as folder:
        infos, gt = _write_frames(folder, split, log, rig, settings)
        dump_map_json(
            osp.join(out, 'gt', 'parts', split, f'{log.log_id}.json'), gt,
            meta=dict(source=f'Argoverse 2 log {log.log_id}'),
            with_scores=False)
        dump_json_atomic(dict(scene=log.log_id, frames=infos,
                              discarded=log.discarded),
                         osp.join(folder, 'frames.json'))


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
            if not osp.exists(osp.join(out, 'meta.json')):
                dump_json_atomic(meta, osp.join(out, 'meta.json'), indent=1)
            write_log(out, split, log, settings)
        names = [i for i, _ in entries]
        assemble_split(out, split, names, meta)
        summary[split] = _summary(out, split, names)
    return summary


def _summary(out, split, names):
    """Logs, frames and discarded frames of a finished split."""
    frames = discarded = 0
    for name in names:
        with open(osp.join(out, split, name, 'frames.json')) as f:
            info = json.load(f)
        frames += len(info['frames'])
        discarded += info.get('discarded', 0)
    return dict(logs=len(names), frames=frames, discarded=discarded)
