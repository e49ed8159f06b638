"""The frames of one nuScenes scene, read from the tables (nothing
written).

Frames are the scene's samples (keyframes, 2 Hz) in time order. A frame's
ego pose and timestamp are those of its ``LIDAR_TOP`` keyframe (as in
MapTR); each of the 6 cameras takes its keyframe image, and its
``cam2ego`` is motion-compensated: it maps the camera, at its own
timestamp, into the ego frame at the LiDAR's timestamp (MapTR's
``sensor2lidar``, here into the ego frame). The LiDAR sweeps of a frame
are its keyframe sweep and up to ``lidar_sweeps - 1`` earlier sweeps along
the ``prev`` links, each with its transform into the frame's ego frame.
Every file a frame needs (images unless ``images=False``, sweeps) is
checked here, before anything is written.
"""
import os.path as osp
from dataclasses import dataclass
from typing import List

import numpy as np

from ..converters import CameraRig
from .tables import NuScenesTables, pose_matrix

__all__ = ['CAMERAS', 'LIDAR', 'NuScenesFrame', 'NuScenesScene',
           'read_scene']

#: The 6 cameras, in MapTR's order.
CAMERAS = ('CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_FRONT_LEFT', 'CAM_BACK',
           'CAM_BACK_LEFT', 'CAM_BACK_RIGHT')
LIDAR = 'LIDAR_TOP'


@dataclass
class NuScenesFrame:
    """One frame (sample) of a scene.

    Attributes:
        sample_token (str): the nuScenes sample.
        timestamp (float): the LiDAR keyframe's time, seconds.
        ego2global (ndarray): (4, 4) ego to the location's map frame.
        cam2ego (ndarray): (6, 4, 4) camera (OpenCV axes) to this frame's
            ego frame, motion-compensated.
        images (list[str]): per camera the JPEG path.
        sweeps (list[tuple]): (``.pcd.bin`` path, (4, 4) LiDAR to this
            frame's ego frame) per sweep, the keyframe's first.
    """

    sample_token: str
    timestamp: float
    ego2global: np.ndarray
    cam2ego: np.ndarray
    images: List[str]
    sweeps: List[tuple]


@dataclass
class NuScenesScene:
    """What the converter needs of one scene.

    Attributes:
        name (str): e.g. ``'scene-0061'``.
        location (str): the map, e.g. ``'singapore-onenorth'``.
        rig (CameraRig): the cameras at full resolution (the first
            frame's calibration; ``cam2ego`` of each frame is in
            :attr:`NuScenesFrame.cam2ego`).
        frames (list[NuScenesFrame]): in time order.
    """

    name: str
    location: str
    rig: CameraRig
    frames: List[NuScenesFrame]


def _record(index: dict, token: str, tables: NuScenesTables, table: str,
            owner: str) -> dict:
    if token not in index:
        raise ValueError(f'{tables.table(table)}: no record {token} (named '
                         f'by {owner})')
    return index[token]


def _sensor2ego(tables, data, frame_global2ego):
    """(4, 4) sensor to the frame's ego frame of a sample_data record, and
    its calibration."""
    owner = f'sample_data {data["token"]}'
    calib = _record(tables.calibrations, data['calibrated_sensor_token'],
                    tables, 'calibrated_sensor', owner)
    pose = _record(tables.ego_poses, data['ego_pose_token'], tables,
                   'ego_pose', owner)
    return frame_global2ego @ pose_matrix(pose) @ pose_matrix(calib), calib


def _data_file(tables, data, kind, hint=''):
    path = osp.join(tables.root, data['filename'])
    if not osp.isfile(path):
        raise FileNotFoundError(f'{kind} file not found: {path} (sample_data '
                                f'{data["token"]}{hint})')
    return path


def _sweeps(tables, lidar, global2ego, count):
    out = []
    data = lidar
    while data is not None and len(out) < count:
        hint = '; --lidar-sweeps 1 reads no earlier sweep' if out else ''
        out.append((_data_file(tables, data, 'LiDAR sweep', hint),
                    _sensor2ego(tables, data, global2ego)[0]))
        data = tables.sample_data.get(data.get('prev') or '')
    return out


def _read_frame(tables, sample, images, lidar_sweeps):
    """A frame and the full-resolution calibration (sizes, K) of its
    cameras."""
    data = tables.keyframes.get(sample['token'], {})
    missing = [c for c in (LIDAR, ) + CAMERAS if c not in data]
    if missing:
        raise ValueError(f'{tables.table("sample_data")}: sample '
                         f'{sample["token"]} has no keyframe of {missing}')
    owner = f'sample_data {data[LIDAR]["token"]}'
    ego2global = pose_matrix(_record(
        tables.ego_poses, data[LIDAR]['ego_pose_token'], tables, 'ego_pose',
        owner))
    global2ego = np.linalg.inv(ego2global)
    cam2ego, K, sizes, paths = [], [], [], []
    for name in CAMERAS:
        transform, calib = _sensor2ego(tables, data[name], global2ego)
        intrinsic = np.asarray(calib['camera_intrinsic'], np.float64)
        if intrinsic.shape != (3, 3):
            raise ValueError(f'{tables.table("calibrated_sensor")}: '
                             f'calibration {calib["token"]} of {name} has '
                             'no 3 x 3 camera_intrinsic')
        if not {'width', 'height'} <= set(data[name]):
            raise ValueError(f'{tables.table("sample_data")}: sample_data '
                             f'{data[name]["token"]} of {name} lacks the '
                             'image width and height')
        cam2ego.append(transform)
        K.append(intrinsic)
        sizes.append((int(data[name]['width']), int(data[name]['height'])))
        paths.append(_data_file(tables, data[name], 'camera image')
                     if images else
                     osp.join(tables.root, data[name]['filename']))
    frame = NuScenesFrame(sample['token'], sample['timestamp'] / 1e6,
                          ego2global, np.stack(cam2ego), paths,
                          _sweeps(tables, data[LIDAR], global2ego,
                                  lidar_sweeps))
    return frame, np.array(K), np.array(sizes, np.int64)


def read_scene(tables: NuScenesTables, name: str, images: bool = True,
               lidar_sweeps: int = 1) -> NuScenesScene:
    """Reads one scene's frames, cameras and sweeps.

    Args:
        tables (NuScenesTables): the release's tables.
        name (str): the scene, e.g. ``'scene-0061'``.
        images (bool): check that the camera images exist (False: their
            paths are not checked).
        lidar_sweeps (int): sweeps per frame, >= 1 (fewer where the
            ``prev`` chain ends).

    Returns:
        NuScenesScene
    """
    if lidar_sweeps < 1:
        raise ValueError(f'lidar_sweeps must be >= 1, got {lidar_sweeps}')
    if name not in tables.scenes:
        raise ValueError(f'{tables.table("scene")}: no scene {name}')
    scene = tables.scenes[name]
    log = _record(tables.logs, scene['log_token'], tables, 'log',
                  f'scene {name}')
    samples = tables.samples.get(scene['token'], [])
    if not samples:
        raise ValueError(f'{tables.table("sample")}: no samples of scene '
                         f'{name}')
    frames, calibration = [], None
    for sample in samples:
        frame, K, sizes = _read_frame(tables, sample, images, lidar_sweeps)
        frames.append(frame)
        if calibration is None:
            calibration = K, sizes, frame.cam2ego
    K, sizes, cam2ego = calibration
    rig = CameraRig(list(CAMERAS), sizes, K, cam2ego, 'nuscenes-scene')
    return NuScenesScene(name, log['location'], rig, frames)
