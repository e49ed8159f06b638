"""Map elements drawn into a bird's-eye-view mask (segmentation
targets)."""
from typing import Sequence

import cv2
import numpy as np

from .map_elements import MapElements

__all__ = ['rasterize_bev']

_SHIFT = 4  # fixed-point bits of OpenCV's sub-pixel drawing


def rasterize_bev(elements: MapElements, pc_range: Sequence[float],
                  size: Sequence[int], thickness: int = 1,
                  fill_classes: Sequence[int] = ()) -> np.ndarray:
    """One BEV mask per class: elements drawn as lines (closed rings of
    ``fill_classes`` filled).

    The grid has W cells along ego x (columns, x_min first) and H cells
    along ego y (rows, y_min first), over the perception range.

    Args:
        elements (MapElements): (N, P, D) elements, ego frame, metres.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        size (Sequence[int]): (H, W) cells.
        thickness (int): line width, cells.
        fill_classes (Sequence[int]): classes drawn as filled polygons.

    Returns:
        ndarray: (C, H, W) uint8 0/1 masks, C = ``max label + 1`` at least
        3 (the map classes).
    """
    height, width = size
    num_classes = max(3, int(elements.labels.max()) + 1 if len(elements)
                      else 3)
    masks = np.zeros((num_classes, height, width), np.uint8)
    if not len(elements):
        return masks
    scale = np.array([width / (pc_range[3] - pc_range[0]),
                      height / (pc_range[4] - pc_range[1])])
    cells = (elements.points[..., :2] - np.asarray(pc_range[:2])) * scale
    fixed = np.round((cells - 0.5) * (1 << _SHIFT)).astype(np.int32)
    for label, line in zip(elements.labels, fixed):
        if label in fill_classes:
            cv2.fillPoly(masks[label], [line], 1, cv2.LINE_8, _SHIFT)
        else:
            cv2.polylines(masks[label], [line], False, 1, thickness,
                          cv2.LINE_8, _SHIFT)
    return masks
