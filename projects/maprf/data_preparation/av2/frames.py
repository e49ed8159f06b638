"""The frames of one Argoverse 2 log, read and matched (nothing written).

Frames are the LiDAR sweep timestamps (as MapTRv2 does), or the pose
stream at 10 Hz for logs without sweeps (``frames_from='poses'``). Each
frame's ego pose is the pose nearest its timestamp; each ring camera's
image is the one nearest in time, and a frame with a camera more than
``max_camera_offset`` away (half the 20 Hz shutter interval, the devkit's
``SynchronizationDB`` rule) is discarded, as MapTRv2 does. A camera's
``cam2ego`` is motion-compensated: it maps the camera, at its own
timestamp, into the ego frame at the frame's timestamp.
"""
import os.path as osp
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from ...geometry import HeightField
from ...utils import check_path_name
from .log_reader import (RING_CAMERAS, ego_height, lidar_ego_height,
                         read_ground_field, read_ground_height, read_poses,
                         read_ring_rig, read_vector_map, resample_timestamps,
                         sensor_timestamps)
from .map_extractor import log_map_elements

__all__ = ['AV2Frame', 'AV2Log', 'read_log']

#: A frame whose nearest pose is farther away is discarded, seconds.
MAX_POSE_OFFSET = 0.05
#: Frame rate of ``frames_from='poses'``, Hz.
POSE_FRAME_RATE = 10.0


@dataclass
class AV2Frame:
    """One frame of a log.

    Attributes:
        timestamp_ns (int): the frame's time, nanoseconds.
        ego2global (ndarray): (4, 4) ego to city, metres.
        cam2ego (ndarray): (C, 4, 4) camera to the frame's ego frame.
        images (list): per camera the JPEG path, or None without images.
    """

    timestamp_ns: int
    ego2global: np.ndarray
    cam2ego: np.ndarray
    images: list


@dataclass
class AV2Log:
    """What the converter needs of one log.

    Attributes:
        log_id (str): the log's id.
        rig (CameraRig): full-resolution ring cameras (static cam2ego).
        distortion (ndarray): (C, 3) radial coefficients k1, k2, k3.
        elements (list[WorldElement]): GT map elements, city frame.
        frames (list[AV2Frame]): the kept frames, in time order.
        ego_height (float): the ego origin's height above the ground,
            metres: from the log's LiDAR (:func:`lidar_ego_height`), or,
            in a log without LiDAR returns (a replay written as a sensor log),
            over the map's ground surface under the poses
            (:func:`ego_height`).
        ego_height_source (str): 'lidar' or 'map'.
        discarded (int): frames dropped for bad synchronisation.
        ground (HeightField, optional): the map's ground-height surface,
            city frame (what hides a map element from a camera).
    """

    log_id: str
    rig: object
    distortion: np.ndarray
    elements: list
    frames: List[AV2Frame]
    ego_height: float
    ego_height_source: str = 'lidar'
    discarded: int = 0
    ground: Optional[HeightField] = None


def _nearest(stamps, query):
    """Index into sorted ``stamps`` nearest each ``query`` and |offset|."""
    if len(stamps) == 1:
        pick = np.zeros(len(query), np.int64)
    else:
        right = np.searchsorted(stamps, query).clip(1, len(stamps) - 1)
        left = right - 1
        pick = np.where(np.abs(stamps[left] - query) <= np.abs(
            stamps[right] - query), left, right)
    return pick, np.abs(stamps[pick] - query)


def _frame_stamps(log_dir, frames_from, pose_stamps):
    if frames_from == 'poses':
        return resample_timestamps(pose_stamps, POSE_FRAME_RATE)
    if frames_from != 'lidar':
        raise ValueError(f"frames_from is 'lidar' or 'poses', got "
                         f'{frames_from!r}')
    lidar = osp.join(log_dir, 'sensors', 'lidar')
    stamps = sensor_timestamps(lidar, '.feather')
    if not len(stamps):
        raise FileNotFoundError(
            f'{lidar}: no LiDAR sweeps to take the frames from (use '
            "frames from 'poses' for logs without sweeps)")
    return stamps


def read_log(log_dir: str, images: bool = True, frames_from: str = 'lidar',
             frame_stride: int = 1, max_frames: Optional[int] = None,
             max_camera_offset: float = 0.025) -> AV2Log:
    """Reads one log: calibration, poses, map, ground height (for the
    labels' occlusion), the ego height (from the LiDAR), frames, matched
    cameras.

    Args:
        log_dir (str): the log folder.
        images (bool): match the camera JPEGs (False: none are needed;
            cameras take the frame's timestamp).
        frames_from (str): 'lidar' (sweep timestamps) or 'poses' (10 Hz).
        frame_stride (int): keep every n-th frame.
        max_frames (int, optional): keep at most this many frames.
        max_camera_offset (float): the largest camera to frame time
            offset, seconds.

    Returns:
        AV2Log
    """
    log_dir = osp.normpath(log_dir)
    log_id = check_path_name(osp.basename(log_dir), f'{log_dir}: log id')
    if frame_stride < 1:
        raise ValueError(f'frame_stride must be >= 1, got {frame_stride}')
    rig, distortion = read_ring_rig(log_dir, RING_CAMERAS)
    pose_stamps, poses = read_poses(log_dir)
    elements = log_map_elements(read_vector_map(log_dir))
    stamps = _frame_stamps(log_dir, frames_from, pose_stamps)
    stamps = stamps[::frame_stride][:max_frames]
    pose_index, pose_offset = _nearest(pose_stamps, stamps)
    keep = pose_offset <= MAX_POSE_OFFSET * 1e9
    cam_pose = np.repeat(pose_index[:, None], len(rig), 1)
    cam_files = [[None] * len(rig) for _ in stamps]
    if images:
        for k, name in enumerate(rig.names):
            folder = osp.join(log_dir, 'sensors', 'cameras', name)
            cam_stamps = sensor_timestamps(folder, '.jpg')
            if not len(cam_stamps):
                raise FileNotFoundError(
                    f'{folder}: no camera images (convert without images '
                    'to skip them)')
            index, offset = _nearest(cam_stamps, stamps)
            keep &= offset <= max_camera_offset * 1e9
            cam_pose[:, k] = _nearest(pose_stamps, cam_stamps[index])[0]
            for f, i in enumerate(index):
                cam_files[f][k] = osp.join(folder, f'{cam_stamps[i]}.jpg')
    frames = []
    for f in np.flatnonzero(keep):
        world2ego = np.linalg.inv(poses[pose_index[f]])
        cam2ego = world2ego @ poses[cam_pose[f]] @ rig.cam2ego
        frames.append(AV2Frame(int(stamps[f]), poses[pose_index[f]],
                               cam2ego, cam_files[f]))
    height, source = lidar_ego_height(log_dir), 'lidar'
    if height is None:  # no returns: a replay written as a sensor log
        height, source = ego_height(poses, read_ground_height(log_dir)), 'map'
    return AV2Log(log_id, rig, distortion, elements, frames, height, source,
                  int((~keep).sum()), read_ground_field(log_dir))
