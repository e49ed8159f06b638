"""2D labels by projecting map elements into the cameras (the paper's
controlled setup): per camera a semantic mask (class id, 255 = none) and an
instance mask (the element's scene-wide id, 0 = none).

Each element is sampled every few centimetres in 3D; a sample is drawn
where it lies in front of the camera and is not hidden (by a crest or a
vehicle): no farther than the farthest surface the renderer sees in the
3 x 3 pixels around it (plus 3 % and 0.2 m); consecutive visible samples
are joined by lines of the configured width. Parts behind the
camera or outside the image are clipped away; the rest of the element
stays.
"""
from typing import List, Sequence

import cv2
import numpy as np
import torch
from scipy import ndimage

from ...geometry import project_points
from ...structures import densify_polyline
from ...structures.labels2d import NO_CLASS
from .rigs import CameraRig

__all__ = ['project_labels']

_SHIFT = 3
#: Draw order: later classes paint over earlier ones.
_ORDER = (2, 1, 0)


def _samples(elements, spacing):
    """Dense 3D samples of all elements: points (M, 3) and element index."""
    points, owner = [], []
    for i, (_, _, polyline) in enumerate(elements):
        points.append(densify_polyline(polyline, spacing))
        owner.append(np.full(len(points[-1]), i))
    return np.concatenate(points), np.concatenate(owner)


def project_labels(elements: Sequence[tuple], rig: CameraRig,
                   distances: List[np.ndarray], width: int = 2,
                   spacing: float = 0.05):
    """Semantic and instance masks of every camera.

    Args:
        elements (Sequence[tuple]): (instance id, class id, points (V, 3)
            ego frame, metres) of the frame's map elements.
        rig (CameraRig): the cameras.
        distances (list[ndarray]): per camera (H, W) metres along each
            pixel's ray to the visible surface (inf for the sky), from the
            renderer; labels hidden behind nearer surfaces are not drawn.
        width (int): line width, pixels.
        spacing (float): 3D sampling step along the elements, metres.

    Returns:
        tuple: ``semantic`` (list of C (H, W) uint8) and ``instance`` (list
        of C (H, W) int32).
    """
    semantic, instance = [], []
    if elements:
        points, owner = _samples(elements, spacing)
        ids = np.array([e[0] for e in elements])
        classes = np.array([e[1] for e in elements])
        starts = np.searchsorted(owner, np.arange(len(elements) + 1))
    for k in range(len(rig)):
        w, h = (int(v) for v in rig.sizes[k])
        sem = np.full((h, w), NO_CLASS, np.uint8)
        ins = np.zeros((h, w), np.int32)
        semantic.append(sem)
        instance.append(ins)
        if not elements:
            continue
        uv, depth = project_points(
            torch.from_numpy(points), torch.from_numpy(rig.K[k]),
            torch.from_numpy(rig.cam2ego[k]))
        uv, depth = uv.numpy(), depth.numpy()
        centre = rig.cam2ego[k][:3, 3]
        ray_length = np.linalg.norm(points - centre, axis=1)
        pixel = np.round(uv).astype(np.int64)
        inside = ((depth > 0.1) & (pixel[:, 0] >= 0) & (pixel[:, 0] < w) &
                  (pixel[:, 1] >= 0) & (pixel[:, 1] < h))
        seen = np.zeros(len(points), dtype=bool)
        # the farthest surface around the sample's pixel: at grazing angles
        # a pixel's centre can see ground metres nearer than the sample
        farthest = ndimage.maximum_filter(distances[k], size=3,
                                          mode='nearest')
        surface = farthest[pixel[inside, 1], pixel[inside, 0]]
        seen[inside] = ray_length[inside] <= surface * 1.03 + 0.2
        fixed = np.round(np.nan_to_num(uv, posinf=0, neginf=0).clip(
            -1e6, 1e6) * (1 << _SHIFT)).astype(np.int32)
        for label in _ORDER:
            for e in np.flatnonzero(classes == label):
                index = starts[e] + np.flatnonzero(
                    seen[starts[e]:starts[e + 1]])
                if not len(index):
                    continue
                runs = np.split(index, np.flatnonzero(np.diff(index) > 1) + 1)
                lines = [fixed[r] for r in runs]
                cv2.polylines(sem, lines, False, int(label), width,
                              cv2.LINE_8, _SHIFT)
                cv2.polylines(ins, lines, False, int(ids[e]), width,
                              cv2.LINE_8, _SHIFT)
    return semantic, instance
