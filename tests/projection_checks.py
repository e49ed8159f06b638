"""Shared by the real-data converter tests: where the drivable area and
the area outside it project in a camera's 2D labels."""
import cv2
import numpy as np
import torch

from projects.maprf.geometry import project_points


def drivable_masks(ego, inside, cam):
    """Label pixels where the drivable area and the area outside it
    project.

    Args:
        ego (ndarray): (M, 3) ground points, ego frame, metres.
        inside (ndarray): (M,) bool, whether each is in the drivable area.
        cam (dict): an info-file camera (``label_K``, ``cam2ego``,
            ``label_width``, ``label_height``).

    Returns:
        list[ndarray]: (H, W) bool masks at the labels' size, road then
        off-road, dilated 7 x 7.
    """
    uv, depth = project_points(
        torch.from_numpy(ego),
        torch.tensor(cam['label_K'], dtype=torch.float64),
        torch.tensor(cam['cam2ego'], dtype=torch.float64))
    uv, depth = np.round(uv.numpy()).astype(int), depth.numpy()
    w, h = cam['label_width'], cam['label_height']
    ok = ((depth > 1) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0)
          & (uv[:, 1] < h))
    masks = []
    for where in (inside, ~inside):
        mask = np.zeros((h, w), np.uint8)
        mask[uv[ok & where, 1], uv[ok & where, 0]] = 1
        masks.append(cv2.dilate(mask, np.ones((7, 7), np.uint8)) > 0)
    return masks
