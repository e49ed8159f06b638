"""Pictures: multi-view overlays, BEV plots, label comparisons and the
MC-NeRF's rendered semantics, and the self-training curves."""
from .frame_figure import CLASS_COLOURS, draw_frame
from .label_comparison import draw_label_comparison
from .rendered_semantics import draw_rendered_semantics
from .round_curves import draw_round_curves

__all__ = ['CLASS_COLOURS', 'draw_frame', 'draw_label_comparison',
           'draw_rendered_semantics', 'draw_round_curves']
