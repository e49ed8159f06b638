"""Checks of a camera's 2D labels (the synthetic world's, the real datasets'
projected ones and users' own), so that bad label files fail on load with
an error that names them."""
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..structures import NO_CLASS, NO_INSTANCE

__all__ = ['check_labels2d', 'SceneInstanceCheck']


def check_labels2d(semantic: np.ndarray, instance: np.ndarray,
                   num_classes: int, where: str,
                   size: Optional[Tuple[int, int]] = None) -> None:
    """Raises a ValueError naming ``where`` if a camera's 2D labels are
    not a valid pair.

    Args:
        semantic (ndarray): (H, W) uint8 class ids, ``NO_CLASS`` (255) for
            none.
        instance (ndarray): (H, W) integer instance ids, 0 for none; an id
            belongs to one class.
        num_classes (int): class ids run from 0 to num_classes - 1.
        where (str): what to name in errors (frame, camera, files).
        size (tuple, optional): the labels' (width, height) that the
            camera's label intrinsics are for (the info file's
            ``label_width`` and ``label_height``), pixels.
    """
    if semantic.ndim != 2 or instance.ndim != 2:
        raise ValueError(f'{where}: label images must be single-channel, got '
                         f'shapes {semantic.shape} and {instance.shape}')
    if semantic.shape != instance.shape:
        raise ValueError(f'{where}: semantic {semantic.shape[::-1]} and '
                         f'instance {instance.shape[::-1]} sizes differ')
    if size is not None and tuple(semantic.shape[::-1]) != tuple(size):
        raise ValueError(f'{where}: labels are {semantic.shape[1]}x'
                         f'{semantic.shape[0]}, the camera\'s label '
                         f'intrinsics are for {size[0]}x{size[1]} '
                         '(label_width x label_height)')
    labelled = semantic != NO_CLASS
    classes = np.unique(semantic[labelled])
    unknown = classes[classes >= num_classes]
    if len(unknown):
        raise ValueError(f'{where}: unknown class ids {unknown.tolist()} '
                         f'(0 to {num_classes - 1}, {NO_CLASS} for none)')
    owned = labelled & (instance != NO_INSTANCE)
    pairs = np.unique(np.stack([instance[owned].astype(np.int64),
                                semantic[owned].astype(np.int64)], 1),
                      axis=0)
    ids, counts = np.unique(pairs[:, 0], return_counts=True)
    if (counts > 1).any():
        shared = ids[counts > 1][:5].tolist()
        raise ValueError(f'{where}: instance ids {shared} are used by more '
                         f'than one class')


class SceneInstanceCheck:
    """Checks across frames that each instance id of a scene keeps one
    class (an id names one element in every frame and camera of its
    scene). Feed it every camera's labels; read ``problems``.
    """

    def __init__(self):
        self._seen: Dict[Tuple[str, int], Tuple[int, str]] = {}
        self.problems: List[str] = []
        self.instances = 0

    def add(self, scene: str, semantic: np.ndarray, instance: np.ndarray,
            where: str) -> None:
        """Adds one camera's labels.

        Args:
            scene (str): the frame's scene.
            semantic (ndarray): (H, W) uint8 class ids.
            instance (ndarray): (H, W) integer instance ids (0 none).
            where (str): the frame and camera, for messages.
        """
        owned = (semantic != NO_CLASS) & (instance != NO_INSTANCE)
        pairs = np.unique(np.stack([instance[owned].astype(np.int64),
                                    semantic[owned].astype(np.int64)], 1),
                          axis=0)
        for instance_id, label in pairs.tolist():
            key = (scene, instance_id)
            first = self._seen.setdefault(key, (label, where))
            if first[1] == where:
                self.instances += 1
            elif first[0] != label:
                self.problems.append(
                    f'scene {scene}: instance {instance_id} is class '
                    f'{first[0]} in {first[1]} but {label} in {where}')
