"""2D labels by projecting map elements into the cameras (the paper's
controlled setup, and the real datasets' converted labels): per camera a
semantic mask (class id, 255 = none) and an instance mask (the element's
scene-wide id, 0 = none), at the labels' own resolution.

Each element is sampled every few centimetres in 3D; a sample is drawn
where it lies in front of the camera, within the annotator's distance of
it and, when the distances to the visible surfaces are known (the
synthetic renderer's), is not hidden (by a crest or a vehicle): no farther
than the farthest surface seen in the 3 x 3 pixels of the distance grid
around it (plus 3 % and 0.2 m); consecutive drawn samples are joined by
lines of the configured width. Parts behind the camera, beyond the
annotator's distance or outside the image are clipped away; the rest of
the element stays.

The distances may come at another resolution of the same camera than the
labels (the renderer's image resolution, coarser than the labels'): a
sample is looked up in the distance grid's pixel that holds it (pixel-
centre scaling), so the 3 x 3 maximum there is the image-resolution
distance field upsampled with a max filter. Near an occluding silhouette
(a crest's top, a vehicle's outline) a label may then reach up to about
one image pixel into the hidden side; ray casting every label sample
instead would cost about as much as rendering the frame again.
"""
from typing import List, Optional, Sequence

import cv2
import numpy as np
import torch
from scipy import ndimage

from ...geometry import project_points
from ...structures import densify_polyline
from ...structures.labels2d import NO_CLASS
from .camera_rig import CameraRig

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
                   distances: Optional[List[np.ndarray]] = None,
                   width: int = 2, spacing: float = 0.05,
                   max_distance: Optional[float] = None):
    """Semantic and instance masks of every camera.

    Args:
        elements (Sequence[tuple]): (instance id, class id, points (V, 3)
            ego frame, metres) of the frame's map elements.
        rig (CameraRig): the cameras at the labels' resolution (sizes and
            intrinsics of the masks), with the frame's ``cam2ego``.
        distances (list[ndarray], optional): per camera (H', W') metres
            along each pixel's ray to the visible surface (inf for the
            sky), from the renderer, at the labels' resolution or another
            one of the same camera (e.g. the images'); labels hidden behind
            nearer surfaces are not drawn. None: nothing hides a label
            (real data).
        width (int): line width, label pixels.
        spacing (float): 3D sampling step along the elements, metres.
        max_distance (float, optional): samples farther than this from the
            camera centre are not drawn (the annotator's distance), metres;
            None: no limit.

    Returns:
        tuple: ``semantic`` (list of C (H, W) uint8) and ``instance`` (list
        of C (H, W) int32), (H, W) the rig's sizes.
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
        pixel = np.round(uv).astype(np.int64)
        inside = ((depth > 0.1) & (pixel[:, 0] >= 0) & (pixel[:, 0] < w) &
                  (pixel[:, 1] >= 0) & (pixel[:, 1] < h))
        ray_length = np.linalg.norm(points - rig.cam2ego[k][:3, 3], axis=1)
        if max_distance is not None:
            inside &= ray_length <= max_distance
        seen = inside.copy()
        if distances is not None:
            seen[inside] = ray_length[inside] <= _farthest_surface(
                distances[k], uv[inside], (w, h)) * 1.03 + 0.2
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


def _farthest_surface(distances: np.ndarray, uv: np.ndarray,
                      size) -> np.ndarray:
    """The farthest surface in the 3 x 3 cells of a distance grid around
    label positions (at grazing angles a pixel's centre can see ground
    metres nearer than the sample).

    Args:
        distances (ndarray): (H', W') metres per pixel of the distance grid.
        uv (ndarray): (M, 2) positions in the labels, pixels.
        size (tuple): (W, H) of the labels, pixels.

    Returns:
        ndarray: (M,) metres.
    """
    farthest = ndimage.maximum_filter(distances, size=3, mode='nearest')
    grid = np.array(farthest.shape[::-1])
    if tuple(grid) == tuple(size):
        cell = np.round(uv).astype(np.int64)
    else:  # pixel-centre scaling into the distance grid
        cell = np.round((uv + 0.5) * grid / np.asarray(size) - 0.5).astype(
            np.int64).clip(0, grid - 1)
    return farthest[cell[:, 1], cell[:, 0]]
