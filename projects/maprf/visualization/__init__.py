"""Pictures: multi-view overlays and BEV plots."""
from .frame_figure import CLASS_COLOURS, draw_frame

__all__ = ['CLASS_COLOURS', 'draw_frame']
