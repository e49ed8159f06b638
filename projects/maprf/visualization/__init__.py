"""Pictures: multi-view overlays, BEV plots and label comparisons."""
from .frame_figure import CLASS_COLOURS, draw_frame
from .label_comparison import draw_label_comparison

__all__ = ['CLASS_COLOURS', 'draw_frame', 'draw_label_comparison']
