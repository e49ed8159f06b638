"""Camera rigs: the cameras' names, image sizes, intrinsics and extrinsics.

Built-in rigs (``rigs/*.json``, full-resolution real calibrations):

- ``nuscenes``: the 6 cameras of nuScenes (scene-0061's calibration),
  1600 x 900.
- ``av2``: the 7 ring cameras of Argoverse 2 (log 7fab2350's calibration),
  2048 x 1550 (the front centre camera is portrait, 1550 x 2048); pinhole,
  the lens distortion is dropped.

A rig is scaled to the image size the network sees; K is scaled under the
pixel-centre convention (:func:`projects.maprf.geometry.scale_intrinsics`).
"""
import os.path as osp
from dataclasses import dataclass
from typing import List

import numpy as np
import torch

from ...geometry import scale_intrinsics
from ...utils import read_json

__all__ = ['CameraRig', 'load_rig', 'scale_rig', 'BUILTIN_RIGS']

BUILTIN_RIGS = ('nuscenes', 'av2')
_RIG_DIR = osp.join(osp.dirname(osp.abspath(__file__)), 'rigs')


@dataclass
class CameraRig:
    """Cameras mounted on the ego vehicle.

    Attributes:
        names (list[str]): C camera names.
        sizes (ndarray): (C, 2) int image width, height, pixels.
        K (ndarray): (C, 3, 3) float64 intrinsics of those images.
        cam2ego (ndarray): (C, 4, 4) float64 camera (OpenCV axes) to ego.
        name (str): the rig's name.
    """

    names: List[str]
    sizes: np.ndarray
    K: np.ndarray
    cam2ego: np.ndarray
    name: str = ''

    def __len__(self) -> int:
        return len(self.names)

    def to_dict(self) -> dict:
        """JSON-ready description (for dataset metadata)."""
        return dict(name=self.name, cameras=[
            dict(name=n, width=int(s[0]), height=int(s[1]), K=k.tolist(),
                 cam2ego=t.tolist())
            for n, s, k, t in zip(self.names, self.sizes, self.K,
                                  self.cam2ego)
        ])


def load_rig(rig: str, image_scale: float) -> CameraRig:
    """A rig scaled to the images the network sees.

    Args:
        rig (str): a built-in rig name (:data:`BUILTIN_RIGS`) or the path of
            a rig JSON file (``{"name", "cameras": [{"name", "width",
            "height", "K", "cam2ego"}]}``, full-resolution calibration).
        image_scale (float): image size factor, e.g. 0.07 turns 1600 x 900
            into 112 x 63 (sizes are rounded; K follows the exact ratio).

    Returns:
        CameraRig
    """
    path = osp.join(_RIG_DIR, f'{rig}.json') if rig in BUILTIN_RIGS else rig
    if not osp.isfile(path):
        raise FileNotFoundError(
            f'camera rig {rig!r}: no such built-in rig {BUILTIN_RIGS} or '
            'file')
    spec = read_json(path, 'camera rig')
    try:
        cameras = spec['cameras']
        full = np.array([[c['width'], c['height']] for c in cameras], float)
        K = np.array([c['K'] for c in cameras], np.float64)
        cam2ego = np.array([c['cam2ego'] for c in cameras], np.float64)
        names = [c['name'] for c in cameras]
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f'{path}: not a camera rig ({e})') from None
    return scale_rig(
        CameraRig(names, full.astype(np.int64), K, cam2ego,
                  spec.get('name', rig)), image_scale)


def scale_rig(rig: CameraRig, image_scale: float) -> CameraRig:
    """The rig for images resized by ``image_scale``.

    Args:
        rig (CameraRig): a rig (usually at full resolution).
        image_scale (float): size factor; sizes are rounded and K follows
            the exact ratio of the rounded size.

    Returns:
        CameraRig
    """
    sizes = np.maximum(np.round(rig.sizes * image_scale), 1).astype(np.int64)
    ratio = sizes / rig.sizes
    K = scale_intrinsics(
        torch.from_numpy(rig.K), torch.from_numpy(ratio[:, 0]),
        torch.from_numpy(ratio[:, 1])).numpy()
    return CameraRig(rig.names, sizes, K, rig.cam2ego, rig.name)
