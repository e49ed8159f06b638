"""The 2D-label format: the one home of its constants.

A camera's 2D labels are two images of the same size (the labels' own
size, which may differ from the camera image's; their intrinsics are the
camera entry's ``label_K``):

- ``semantic``: (H, W) uint8 class id (:data:`MAP_CLASSES` order),
  :data:`NO_CLASS` where no map element is;
- ``instance``: (H, W) integer instance id, :data:`NO_INSTANCE` where none
  is; on disk a 16-bit PNG. An id names one map element in every frame and
  camera of its scene (the annotation assumption the ray groups of the
  label generators rely on), and belongs to one class.

Users' own labels live in a folder as :func:`labels2d_file_names` names
them.
"""
import os.path as osp
from typing import Tuple

__all__ = ['NO_CLASS', 'NO_INSTANCE', 'MAX_INSTANCE', 'labels2d_file_names']

#: Semantic value of pixels without a map element.
NO_CLASS = 255
#: Instance value of pixels without a map element.
NO_INSTANCE = 0
#: The largest instance id (instance masks are 16-bit PNGs).
MAX_INSTANCE = 2**16 - 1


def labels2d_file_names(folder: str, token: str,
                        camera: str) -> Tuple[str, str]:
    """The semantic and instance PNGs of a frame's camera in a folder of
    users' own 2D labels: ``<folder>/<token>/<camera>_semantic.png`` and
    ``..._instance.png``.

    Args:
        folder (str): the labels' folder.
        token (str): the frame's token, ``<scene>/<frame index>``.
        camera (str): the camera's name.

    Returns:
        tuple: (semantic path, instance path).
    """
    stem = osp.join(folder, token, camera)
    return f'{stem}_semantic.png', f'{stem}_instance.png'
