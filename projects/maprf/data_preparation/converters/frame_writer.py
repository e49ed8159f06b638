"""Writing one frame of a converted scene: the projected 2D labels of every
camera at the labels' resolution
(``<frame>/<camera>_{semantic,instance}.png``), the frame's info entry
(:mod:`..info_schema`) and its GT sample. The images are the caller's
(rendered, linked or re-encoded)."""
import os
import os.path as osp
from typing import Dict, List, Optional, Tuple

import cv2
import numpy as np

from ...structures import MapJSONSample, labels2d_file_names
from ...datasets.info_schema import (camera_entry, frame_entry, frame_name,
                                     frame_token)
from .camera_rig import CameraRig
from .label_projection import project_labels

__all__ = ['write_png', 'write_frame_labels', 'write_frame']


def write_png(path: str, array: np.ndarray) -> None:
    """Writes a PNG (``OSError`` naming the file if that fails).

    Args:
        path (str): the file.
        array (ndarray): (H, W) uint8 or uint16 image.
    """
    if not cv2.imwrite(path, array):
        raise OSError(f'could not write {path}')


def write_frame_labels(folder: str, split: str, scene: str, index: int,
                       pieces: list, rig: CameraRig, label_rig: CameraRig,
                       label_width: int, max_distance: float,
                       distances: Optional[List[np.ndarray]] = None
                       ) -> List[dict]:
    """Projects one frame's map elements into every camera at the labels'
    resolution and writes the label PNGs
    ``<folder>/<frame>/<camera>_{semantic,instance}.png``.

    Args:
        folder (str): the scene's (partial) folder, which becomes
            ``<split>/<scene>/`` of the data root.
        split (str): the split, for the paths in the camera entries.
        scene (str): the scene's name.
        index (int): the frame's index in the scene.
        pieces (list): (instance id, class id, points (V, 3) ego frame,
            metres) per element piece the annotator may see
            (:func:`nearby_elements`), ids at most ``MAX_INSTANCE``.
        rig (CameraRig): the cameras as the network sees them, with this
            frame's ``cam2ego`` (the info's image size and ``K``).
        label_rig (CameraRig): the same cameras at the labels' resolution
            (the masks' sizes and ``label_K``).
        label_width (int): line width, label pixels.
        max_distance (float): the annotator's distance: nothing farther
            from a camera is labelled in it, metres.
        distances (list[ndarray], optional): per camera (H, W) metres to
            the visible surface (the synthetic renderer's, at the images'
            or the labels' resolution), for occlusion; None: pinhole
            projection that nothing hides (real data).

    Returns:
        list[dict]: the camera entries (:func:`camera_entry`; the image
        ``<split>/<scene>/<frame>/<camera>.jpg`` is not written here).
    """
    semantic, instance = project_labels(pieces, label_rig, distances,
                                        label_width,
                                        max_distance=max_distance)
    os.makedirs(osp.join(folder, frame_name(index)), exist_ok=True)
    token = frame_token(scene, index)
    cams = []
    for k, name in enumerate(rig.names):
        semantic_file, instance_file = labels2d_file_names(
            folder, frame_name(index), name)
        write_png(semantic_file, semantic[k])
        write_png(instance_file, instance[k].astype(np.uint16))
        cams.append(camera_entry(split, token, name, rig.sizes[k], rig.K[k],
                                 rig.cam2ego[k], label_rig.sizes[k],
                                 label_rig.K[k]))
    return cams


def write_frame(folder: str, split: str, scene: str, index: int,
                timestamp: float, ego2global: np.ndarray, gt: list,
                neighbours: Dict[str, Optional[int]], *, label_pieces: list,
                rig: CameraRig, label_rig: CameraRig, label_width: int,
                max_distance: float,
                distances: Optional[List[np.ndarray]] = None
                ) -> Tuple[dict, MapJSONSample]:
    """Writes one frame's 2D labels (:func:`write_frame_labels`) and
    returns its info entry and GT sample.

    Args:
        folder (str): the scene's (partial) folder.
        split (str): the split.
        scene (str): the scene's name.
        index (int): the frame's index in the scene.
        timestamp (float): seconds.
        ego2global (ndarray): (4, 4) ego to world frame, metres.
        gt (list): the frame's GT pieces, clipped to the perception range
            (:func:`frame_elements`).
        neighbours (dict): offset (seconds, str) -> index of the frame
            there, or None (a row of :func:`neighbour_frames`).
        label_pieces (list): the pieces the 2D labels are drawn from
            (:func:`nearby_elements`).
        rig (CameraRig): the cameras as the network sees them, with this
            frame's ``cam2ego``.
        label_rig (CameraRig): the cameras at the labels' resolution.
        label_width (int): line width, label pixels.
        max_distance (float): the annotator's distance, metres.
        distances (list[ndarray], optional): see
            :func:`write_frame_labels`.

    Returns:
        tuple: the frame entry (:func:`frame_entry`) and the GT sample
        (MapJSONSample of ``gt``, ego frame).
    """
    cams = write_frame_labels(folder, split, scene, index, label_pieces, rig,
                              label_rig, label_width, max_distance,
                              distances)
    entry = frame_entry(scene, index, timestamp, ego2global, cams,
                        neighbours)
    return entry, MapJSONSample(entry['token'], [p[1] for p in gt],
                                [p[2] for p in gt])
