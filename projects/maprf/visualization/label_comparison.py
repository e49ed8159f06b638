"""Label sets against the GT for one frame: a bird's-eye view and a side
view (height against distance ahead), one panel pair per label set."""
from typing import Dict

import matplotlib

from ..structures import MAP_CLASSES, MapJSONSample
from ..utils import atomic_write
from .frame_figure import CLASS_COLOURS

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ['draw_label_comparison']


def _draw(bev, side, sample, style, width, prefix):
    drawn = set()
    for label, points in zip(sample.labels, sample.polylines):
        colour = CLASS_COLOURS[label] / 255
        name = f'{prefix}{MAP_CLASSES[label]}'
        bev.plot(points[:, 1], points[:, 0], style, color=colour, lw=width,
                 label=None if name in drawn else name)
        side.plot(points[:, 0], points[:, 2], style, color=colour, lw=width)
        drawn.add(name)


def draw_label_comparison(gt: MapJSONSample,
                          label_sets: Dict[str, MapJSONSample],
                          out_file: str,
                          pc_range=(-30.0, -15.0, -5.0, 30.0, 15.0,
                                    3.0)) -> None:
    """Writes a PNG comparing label sets with the GT of one frame.

    Args:
        gt (MapJSONSample): the frame's GT, ego frame.
        label_sets (dict[str, MapJSONSample]): name -> the frame's labels.
        out_file (str): the PNG (written atomically).
        pc_range (tuple): the perception range, metres.
    """
    cols = len(label_sets)
    fig, axes = plt.subplots(2, cols, figsize=(4.2 * cols, 9),
                             gridspec_kw=dict(height_ratios=[3, 1]),
                             squeeze=False)
    for c, (name, labels) in enumerate(label_sets.items()):
        bev, side = axes[0, c], axes[1, c]
        _draw(bev, side, gt, '-', 3.0, 'GT ')
        _draw(bev, side, labels, '--', 1.2, '')
        bev.set_xlim(pc_range[4], pc_range[1])
        bev.set_ylim(pc_range[0], pc_range[3])
        bev.set_aspect('equal')
        bev.set_title(f'{name} (dashed) vs GT (solid)', fontsize=9)
        bev.set_xlabel('y (m, left)')
        bev.set_ylabel('x (m, forward)')
        side.set_xlim(pc_range[0], pc_range[3])
        side.set_xlabel('x (m, forward)')
        side.set_ylabel('z (m)')
        side.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6, loc='lower right')
    fig.suptitle(gt.token, fontsize=10)
    fig.tight_layout()
    with atomic_write(out_file, 'wb') as f:
        fig.savefig(f, format='png', dpi=100)
    plt.close(fig)
