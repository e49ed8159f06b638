"""One camera's 2D labels beside what the MC-NeRF renders for it: the
rendered class (the most likely, shaded by its probability) and the
opacity."""
import matplotlib
import numpy as np

from ..utils import atomic_write
from .frame_figure import CLASS_COLOURS

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ['draw_rendered_semantics']


def _class_image(semantic: np.ndarray) -> np.ndarray:
    """(H, W) class ids (255 none) -> (H, W, 3) uint8 colours on white."""
    out = np.full(semantic.shape + (3, ), 255, np.uint8)
    known = semantic < len(CLASS_COLOURS)
    out[known] = CLASS_COLOURS[semantic[known]]
    return out


def draw_rendered_semantics(semantic: np.ndarray, probabilities: np.ndarray,
                            opacity: np.ndarray, out_file: str,
                            title: str = '') -> None:
    """Writes a PNG: the 2D labels, the rendered semantics and the
    rendered opacity of one camera.

    Args:
        semantic (ndarray): (H, W) uint8 2D class labels (255 none).
        probabilities (ndarray): (H, W, C) rendered class probabilities.
        opacity (ndarray): (H, W) rendered opacity in [0, 1].
        out_file (str): the PNG (written atomically).
        title (str): the figure's title (e.g. token and camera).
    """
    best = probabilities.argmax(-1)
    strength = probabilities.max(-1)[..., None]
    rendered = (255 - strength * (255 - CLASS_COLOURS[best].astype(
        np.float64))).astype(np.uint8)
    height, width = semantic.shape
    fig, axes = plt.subplots(1, 3, figsize=(3 * 4.2, 4.2 * height / width
                                            + 0.8))
    panels = ((_class_image(semantic), '2D labels'),
              (rendered, 'rendered semantics (MC-NeRF)'),
              (opacity, 'rendered opacity'))
    for ax, (image, name) in zip(axes, panels):
        ax.imshow(image, cmap='gray_r', vmin=0.0, vmax=1.0,
                  interpolation='nearest')
        ax.set_title(name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with atomic_write(out_file, 'wb') as f:
        fig.savefig(f, format='png', dpi=110)
    plt.close(fig)
