"""One frame as a picture: the camera images with their 2D labels
overlaid (at the labels' own size: an image of another size is resized to
it), and a bird's-eye view of the map elements (GT and, optionally,
predictions, which are also projected into the images)."""
from typing import Optional

import cv2
import matplotlib
import numpy as np
import torch

from ..geometry import project_points
from ..structures import MAP_CLASSES, MapJSONSample, densify_polyline
from ..utils import atomic_write

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import patheffects  # noqa: E402

__all__ = ['CLASS_COLOURS', 'draw_frame']

#: RGB colour of each class (divider, ped_crossing, boundary).
CLASS_COLOURS = np.array([[230, 60, 40], [40, 90, 240], [40, 200, 70]],
                         np.uint8)
#: A dark outline that sets projected predictions off the label overlay.
_OUTLINE = [patheffects.Stroke(linewidth=2.6, foreground='black'),
            patheffects.Normal()]


def _overlay(image, semantic, alpha=0.65):
    """The image at the labels' size with the labels' colours blended
    in."""
    height, width = semantic.shape
    if image.shape[:2] != (height, width):
        image = cv2.resize(image, (width, height),
                           interpolation=cv2.INTER_LINEAR)
    out = image.astype(np.float32)
    known = semantic < len(CLASS_COLOURS)
    out[known] = (1 - alpha) * out[known] + alpha * CLASS_COLOURS[
        semantic[known]]
    return out.astype(np.uint8)


def _draw_elements(ax, sample, style, label_prefix):
    drawn = set()
    for label, points in zip(sample.labels, sample.polylines):
        name = MAP_CLASSES[label]
        ax.plot(points[:, 1], points[:, 0], style,
                color=CLASS_COLOURS[label] / 255, lw=1.5,
                label=None if name in drawn else f'{label_prefix}{name}')
        drawn.add(name)


def _draw_projected(ax, sample, cam, size, min_depth=0.5):
    """Elements with 3D points projected into a camera's labels (dashed;
    the parts in front of the camera), ``size`` (H, W) the labels'."""
    height, width = size
    for label, points in zip(sample.labels, sample.polylines):
        if points.shape[1] < 3:
            continue
        dense = densify_polyline(points, 0.5)
        uv, depth = project_points(
            torch.as_tensor(dense),
            torch.as_tensor(cam.get('label_K', cam['K'])),
            torch.as_tensor(cam['cam2ego']))
        uv = uv.numpy()
        uv[depth.numpy() < min_depth] = np.nan
        ax.plot(uv[:, 0], uv[:, 1], '--', color=CLASS_COLOURS[label] / 255,
                lw=1.3, path_effects=_OUTLINE)
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)


def _layout(cams):
    """Camera order for two rows: forward-looking cameras left to right,
    then the backward-looking ones (back-left, back, back-right)."""
    azimuth = np.array([
        np.degrees(np.arctan2(c['cam2ego'][1, 2], c['cam2ego'][0, 2]))
        for c in cams
    ])
    front = [i for i in np.argsort(-azimuth) if abs(azimuth[i]) <= 90]
    back = [i for i in np.argsort(azimuth % 360) if abs(azimuth[i]) > 90]
    return front, back


def draw_frame(sample: dict, gt: Optional[MapJSONSample], out_file: str,
               prediction: Optional[MapJSONSample] = None,
               pc_range=(-30.0, -15.0, -5.0, 30.0, 15.0, 3.0),
               score_threshold: float = 0.3,
               reference_name: str = 'GT') -> None:
    """Writes a PNG of one frame.

    Args:
        sample (dict): a sample of the contract (images and ``labels2d``
            loaded; each camera drawn at its labels' size, ``label_K``).
        gt (MapJSONSample, optional): the frame's GT elements, ego frame.
        out_file (str): the PNG to write (atomically).
        prediction (MapJSONSample, optional): predicted elements, drawn
            dashed where their score passes ``score_threshold``, in the
            BEV and (3D points) projected into the images.
        pc_range (tuple): perception range drawn in the BEV, metres.
        score_threshold (float): predictions below it are not drawn.
        reference_name (str): what ``gt`` is, for the legend (e.g. a
            label set's name).
    """
    cams = sample['cams']
    if prediction is not None:
        keep = prediction.scores >= score_threshold
        confident = MapJSONSample(
            prediction.token, prediction.labels[keep],
            [p for p, k in zip(prediction.polylines, keep) if k])
    rows = [r for r in _layout(cams) if r]
    cols = max(len(r) for r in rows)
    fig = plt.figure(figsize=(4 * cols + 3.2, 2.6 * len(rows) + 1))
    grid = fig.add_gridspec(len(rows), cols + 1,
                            width_ratios=[1] * cols + [0.8])
    for r, row in enumerate(rows):
        for c, k in enumerate(row):
            ax = fig.add_subplot(grid[r, c])
            semantic = sample['labels2d'][k]['semantic']
            ax.imshow(_overlay(cams[k]['image'], semantic))
            ax.set_title(cams[k]['name'], fontsize=8)
            ax.axis('off')
            if prediction is not None:
                _draw_projected(ax, confident, cams[k], semantic.shape)
    bev = fig.add_subplot(grid[:, cols])
    if gt is not None:
        _draw_elements(bev, gt, '-', f'{reference_name} ')
    if prediction is not None:
        _draw_elements(bev, confident, '--', 'pred ')
    bev.add_patch(plt.Rectangle((-1.0, -1.0), 2.0, 4.5, color='0.3'))
    bev.set_xlim(pc_range[4], pc_range[1])  # y left to the left
    bev.set_ylim(pc_range[0], pc_range[3])
    bev.set_aspect('equal')
    bev.set_xlabel('y (m, left)')
    bev.set_ylabel('x (m, forward)')
    bev.set_title(f'{sample["token"]}: BEV', fontsize=8)
    bev.legend(fontsize=6, loc='lower right')
    fig.tight_layout()
    with atomic_write(out_file, 'wb') as f:
        fig.savefig(f, format='png', dpi=110)
    plt.close(fig)
