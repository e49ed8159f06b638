"""Label generators: weak 3D labels from 2D labels (IPM), pseudo labels
from the MC-NeRF or from the map model's own kept predictions; their
common base, the shared polyline fitting, and writing label sets."""
from .base_label_generator import BaseLabelGenerator
from .elevation_search import ReprojectionConsistency, search_elevations
from .ground_model import GroundModel
from .ipm_labeler import IPMLabeler
from .label_set_writer import (LabelSetWriter, label_set_provenance,
                               write_label_set)
from .multi_view_fit import InstanceViews, fit_offsets, support_costs
from .multi_view_labeler import MultiViewLabeler
from .nerf_labeler import NeRFLabeler
from .polyline_fitting import (fit_instances, fit_polygon, fit_rectangle,
                               order_open, split_curves, voxel_centres)
from .prediction_labeler import PredictionLabeler

__all__ = [
    'BaseLabelGenerator', 'GroundModel', 'InstanceViews', 'IPMLabeler',
    'LabelSetWriter', 'MultiViewLabeler', 'NeRFLabeler', 'fit_offsets',
    'support_costs', 'PredictionLabeler', 'ReprojectionConsistency',
    'fit_instances', 'fit_polygon', 'fit_rectangle',
    'label_set_provenance', 'order_open', 'search_elevations',
    'split_curves', 'voxel_centres', 'write_label_set'
]
