"""The info file's frame and camera entries: the one place that builds
and checks them (every converter writes them, BaseMapDataset reads them).

``infos/<split>.json`` is ``{"meta": {...}, "frames": [frame, ...]}``::

    frame = {"token": "<scene>/<frame index, 3 digits>", "scene": ...,
             "frame_index": 12, "timestamp": 1.2 (seconds),
             "ego2global": 4 x 4 (ego to world, metres),
             "cams": [camera, ...],
             "neighbours": {"-2.0": "<scene>/<frame>" or null, ...}}
    camera = {"name": ..., "image": "<split>/<token>/<name>.jpg",
              "semantic": "<split>/<token>/<name>_semantic.png",
              "instance": "<split>/<token>/<name>_instance.png",
              "width": W, "height": H (pixels),
              "K": 3 x 3 (intrinsics of that image),
              "cam2ego": 4 x 4 (camera, OpenCV axes, to ego, metres),
              "label_width": W', "label_height": H' (pixels),
              "label_K": 3 x 3 (intrinsics of the 2D labels)}

Paths are relative to the data root. The 2D labels have their own size
and intrinsics (the camera's native resolution for real data, the label
scale for the synthetic world), the same camera seen at another
resolution. ``width``, ``height`` and the label keys are always written; a
reader that lacks the label keys takes the image's (an info file written
before labels had their own size), one that lacks ``width`` and
``height`` takes the image's size.
"""
import os.path as osp
from typing import Optional, Tuple

import numpy as np

from ..structures import labels2d_file_names

__all__ = ['FRAME_KEYS', 'CAMERA_KEYS', 'frame_name', 'frame_token',
           'camera_entry', 'label_geometry', 'frame_entry', 'check_frame']

#: The keys every frame entry must have.
FRAME_KEYS = ('token', 'scene', 'frame_index', 'timestamp', 'ego2global',
              'cams', 'neighbours')
#: The keys every camera entry must have.
CAMERA_KEYS = ('name', 'image', 'semantic', 'instance', 'K', 'cam2ego')


def frame_name(index: int) -> str:
    """A frame's folder name in its scene's folder, the token's suffix.

    Args:
        index (int): the frame's index in the scene.

    Returns:
        str: 3 digits, e.g. ``'007'``.
    """
    return f'{index:03d}'


def frame_token(scene: str, index: int) -> str:
    """A frame's token, ``<scene>/<frame name>``.

    Args:
        scene (str): the scene's name.
        index (int): the frame's index in the scene.

    Returns:
        str: e.g. ``'scene-0061/007'``.
    """
    return f'{scene}/{frame_name(index)}'


def camera_entry(split: str, token: str, name: str, size, K: np.ndarray,
                 cam2ego: np.ndarray, label_size,
                 label_K: np.ndarray) -> dict:
    """One camera's entry of a frame (the files under
    ``<split>/<token>/``).

    Args:
        split (str): the split's folder, relative to the data root.
        token (str): the frame's token (:func:`frame_token`).
        name (str): the camera's name.
        size (Sequence[int]): (width, height) of its image, pixels.
        K (ndarray): (3, 3) intrinsics of that image, pixels.
        cam2ego (ndarray): (4, 4) camera (OpenCV axes) to ego, metres.
        label_size (Sequence[int]): (width, height) of its 2D labels,
            pixels.
        label_K (ndarray): (3, 3) intrinsics of the 2D labels, pixels.

    Returns:
        dict: ``name``, ``image``, ``semantic``, ``instance``, ``width``,
        ``height``, ``K``, ``cam2ego``, ``label_width``, ``label_height``
        and ``label_K`` (module docstring).
    """
    semantic, instance = labels2d_file_names(split, token, name)
    return dict(name=name, image=osp.join(split, token, name) + '.jpg',
                semantic=semantic, instance=instance, width=int(size[0]),
                height=int(size[1]), K=np.asarray(K).tolist(),
                cam2ego=np.asarray(cam2ego).tolist(),
                label_width=int(label_size[0]),
                label_height=int(label_size[1]),
                label_K=np.asarray(label_K).tolist())


def label_geometry(cam: dict) -> Tuple[np.ndarray, Optional[tuple]]:
    """The intrinsics and size of a camera entry's 2D labels.

    Args:
        cam (dict): a camera entry as read from an info file.

    Returns:
        tuple: ``label_K`` (3, 3) float64 pixels and ``label_size``
        (width, height) pixels; an entry without the label keys (written
        before labels had their own size) gives the image's ``K`` and
        (``width``, ``height``), or None for the size where it has
        neither.
    """
    if 'label_K' in cam and 'label_width' in cam and 'label_height' in cam:
        return (np.asarray(cam['label_K'], np.float64),
                (int(cam['label_width']), int(cam['label_height'])))
    size = ((int(cam['width']), int(cam['height']))
            if 'width' in cam and 'height' in cam else None)
    return np.asarray(cam['K'], np.float64), size


def frame_entry(scene: str, index: int, timestamp: float,
                ego2global: np.ndarray, cams: list,
                neighbours: dict) -> dict:
    """One frame's entry of an info file.

    Args:
        scene (str): the scene's name, the token's prefix.
        index (int): the frame's index in the scene.
        timestamp (float): seconds.
        ego2global (ndarray): (4, 4) ego to world frame, metres.
        cams (list): the camera entries (:func:`camera_entry`).
        neighbours (dict): offset (seconds, str) -> index of the frame
            there in the scene, or None.

    Returns:
        dict: ``token``, ``scene``, ``frame_index``, ``timestamp``,
        ``ego2global``, ``cams`` and ``neighbours`` (offset -> token or
        None).
    """
    return dict(
        token=frame_token(scene, index), scene=scene, frame_index=index,
        timestamp=float(timestamp), ego2global=np.asarray(ego2global).tolist(),
        cams=cams,
        neighbours={k: None if v is None else frame_token(scene, v)
                    for k, v in neighbours.items()})


def _missing(entry, keys) -> list:
    """The keys an entry lacks (all of them if it is not a dict)."""
    if not isinstance(entry, dict):
        return list(keys)
    return [k for k in keys if k not in entry]


def check_frame(frame: dict, where: str) -> None:
    """Raises if a frame entry (as read from an info file) lacks a key.

    Args:
        frame (dict): the entry.
        where (str): the file it comes from, named in the error (e.g. the
            info file's path).

    Raises:
        ValueError: names ``where``, the frame's token (or that it has
            none), the camera's name if a camera entry is incomplete, and
            the missing keys.
    """
    missing = _missing(frame, FRAME_KEYS)
    if missing:
        token = frame.get('token') if isinstance(frame, dict) else None
        raise ValueError(f'{where}: frame {token or "(without a token)"} '
                         f'lacks {missing}')
    if not isinstance(frame['cams'], list):
        raise ValueError(f'{where}: frame {frame["token"]}: cams must be a '
                         'list of camera entries')
    for i, cam in enumerate(frame['cams']):
        missing = _missing(cam, CAMERA_KEYS)
        if missing:
            name = cam.get('name', i) if isinstance(cam, dict) else i
            raise ValueError(f'{where}: frame {frame["token"]}, camera '
                             f'{name} lacks {missing}')
