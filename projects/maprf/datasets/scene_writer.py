"""Writing one converted scene of a real dataset: the scene's folder,
swapped in whole, and the projected 2D labels of each frame.

Shared by the dataset converters (nuScenes; the layout of the synthetic
generator and the Argoverse 2 converter): a scene is written into
``<split>/.<scene>.partial/`` and renamed to ``<split>/<scene>/`` when
complete, so an interrupted or failed run leaves no half-written scene.
"""
import contextlib
import os
import os.path as osp
import shutil

import cv2
import numpy as np

from .synthetic.labels2d import project_labels
from .synthetic.rigs import CameraRig

__all__ = ['check_common_settings', 'scene_folder', 'write_png',
           'write_frame_labels', 'frame_info']


def check_common_settings(settings) -> None:
    """Normalizes and checks the settings every converter has, in place:
    ``pc_range`` (x_min, y_min, z_min, x_max, y_max, z_max, metres),
    ``neighbour_offsets`` (seconds) and ``image_scale`` (in (0, 1]).

    Args:
        settings: a converter's settings dataclass.

    Raises:
        ValueError: a bad range or scale.
    """
    settings.pc_range = tuple(float(v) for v in settings.pc_range)
    settings.neighbour_offsets = tuple(
        float(v) for v in settings.neighbour_offsets)
    r = settings.pc_range
    if len(r) != 6 or not all(r[i] < r[i + 3] for i in range(3)):
        raise ValueError(f'pc_range is x_min, y_min, z_min, x_max, y_max, '
                         f'z_max, got {r}')
    if not 0 < settings.image_scale <= 1:
        raise ValueError(f'image_scale must be in (0, 1], got '
                         f'{settings.image_scale}')


@contextlib.contextmanager
def scene_folder(root: str, split: str, scene: str):
    """A fresh ``<split>/.<scene>.partial/`` folder that replaces
    ``<split>/<scene>/`` when the block ends without error, and is removed
    when it raises (an older finished scene stays as it was).

    Args:
        root (str): the data root.
        split (str): the split.
        scene (str): the scene's folder name.

    Yields:
        str: the partial folder to write into.
    """
    final = osp.join(root, split, scene)
    partial = osp.join(root, split, f'.{scene}.partial')
    trash = osp.join(root, split, f'.{scene}.old')
    for leftover in (partial, trash):
        shutil.rmtree(leftover, ignore_errors=True)
    try:
        os.makedirs(partial)
        yield partial
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    # an old scene is renamed away first: no crash leaves a half-deleted
    # scene under the final name
    if osp.exists(final):
        os.replace(final, trash)
    os.replace(partial, final)
    shutil.rmtree(trash, ignore_errors=True)


def write_png(path: str, array: np.ndarray) -> None:
    """Writes a PNG (``OSError`` naming the file if that fails).

    Args:
        path (str): the file.
        array (ndarray): (H, W) uint8 or uint16 image.
    """
    if not cv2.imwrite(path, array):
        raise OSError(f'could not write {path}')


def write_frame_labels(folder: str, prefix: str, frame: str, pieces: list,
                       rig: CameraRig, label_width: int) -> list:
    """Projects one frame's GT pieces into every camera (pinhole, without
    occlusion: nothing hides a label) and writes the label PNGs
    ``<folder>/<frame>/<camera>_{semantic,instance}.png``.

    Args:
        folder (str): the scene's (partial) folder.
        prefix (str): that folder relative to the data root
            (``<split>/<scene>``), for the paths in the camera infos.
        frame (str): the frame's folder name, e.g. ``'000'``.
        pieces (list): (instance id, class id, points (V, 3) ego frame,
            metres) per GT piece, ids < 65536.
        rig (CameraRig): the cameras as the network sees them, with this
            frame's ``cam2ego``.
        label_width (int): line width, pixels.

    Returns:
        list[dict]: per camera ``name``, ``image`` (``<prefix>/<frame>/
        <camera>.jpg``; not written here), ``semantic``, ``instance``,
        ``width``, ``height``, ``K`` (3 x 3) and ``cam2ego`` (4 x 4), the
        info files' camera entries.
    """
    unseen = [np.full((h, w), np.inf) for w, h in rig.sizes]
    semantic, instance = project_labels(pieces, rig, unseen, label_width)
    os.makedirs(osp.join(folder, frame), exist_ok=True)
    cams = []
    for k, name in enumerate(rig.names):
        write_png(osp.join(folder, frame, f'{name}_semantic.png'),
                  semantic[k])
        write_png(osp.join(folder, frame, f'{name}_instance.png'),
                  instance[k].astype(np.uint16))
        rel = osp.join(prefix, frame, name)
        cams.append(
            dict(name=name, image=f'{rel}.jpg',
                 semantic=f'{rel}_semantic.png',
                 instance=f'{rel}_instance.png',
                 width=int(rig.sizes[k, 0]), height=int(rig.sizes[k, 1]),
                 K=rig.K[k].tolist(), cam2ego=rig.cam2ego[k].tolist()))
    return cams


def frame_info(scene: str, index: int, timestamp: float,
               ego2global: np.ndarray, cams: list, neighbours: dict) -> dict:
    """One frame's entry of an info file (BaseMapDataset's format).

    Args:
        scene (str): the scene's name, the token's prefix.
        index (int): the frame's index in the scene.
        timestamp (float): seconds.
        ego2global (ndarray): (4, 4) ego to world frame, metres.
        cams (list): the camera entries (:func:`write_frame_labels`).
        neighbours (dict): offset (seconds, str) -> index of the frame
            there, or None (a row of ``neighbour_frames``).

    Returns:
        dict: ``token`` (``<scene>/<index>``, 3 digits), ``scene``,
        ``frame_index``, ``timestamp``, ``ego2global``, ``cams`` and
        ``neighbours`` (offset -> token or None).
    """
    return dict(
        token=f'{scene}/{index:03d}', scene=scene, frame_index=index,
        timestamp=float(timestamp), ego2global=np.asarray(ego2global).tolist(),
        cams=cams,
        neighbours={k: None if v is None else f'{scene}/{v:03d}'
                    for k, v in neighbours.items()})
