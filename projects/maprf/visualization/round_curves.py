"""Label and model mAP per self-training round (the paper's Fig. 4)."""
from typing import Sequence

import matplotlib

from ..utils import atomic_write

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ['draw_round_curves']


def _series(rounds, key, space):
    points = [(r['round'], r[key][space]['mAP']) for r in rounds
              if r.get(key) and space in r[key]]
    return [p[0] for p in points], [p[1] for p in points]


def draw_round_curves(rounds: Sequence[dict], out_file: str) -> None:
    """Writes a PNG of validation mAP (the map model of each round) and
    label-set mAP (what each round trained on, where measured) against the
    round, 3D and BEV side by side.

    Args:
        rounds (Sequence[dict]): ``report.json``'s entries (``round``,
            ``val``, ``label_quality``).
        out_file (str): the PNG (written atomically).
    """
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), squeeze=False)
    for ax, space in zip(axes[0], ('3d', 'bev')):
        for key, name, style in (('val', 'map model (val)', 'o-'),
                                 ('label_quality', 'labels (train)', 's--')):
            x, y = _series(rounds, key, space)
            if x:
                ax.plot(x, y, style, label=name)
        ax.set_title(f'{space.upper()} mAP per round', fontsize=10)
        ax.set_xlabel('self-training round')
        ax.set_ylabel('mAP')
        ax.set_xticks([r['round'] for r in rounds])
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_write(out_file, 'wb') as f:
        fig.savefig(f, format='png', dpi=100)
    plt.close(fig)
