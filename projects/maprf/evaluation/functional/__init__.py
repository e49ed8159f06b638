"""The Chamfer-AP protocol as pure functions (numpy and shapely)."""
from .average_precision import average_precision
from .buffer_overlap import buffers_intersect, interior_points
from .chamfer_distance import chamfer_distance_pairs, chamfer_lower_bound
from .element_distances import (ElementDistances, element_distances,
                                nearest_distances)
from .protocol import TIE_ORDER, ChamferAPResult, chamfer_ap
from .tpfp import nearest_gt, score_order, true_positives

__all__ = [
    'average_precision', 'buffers_intersect', 'interior_points',
    'chamfer_distance_pairs', 'chamfer_lower_bound', 'ElementDistances',
    'element_distances', 'nearest_distances', 'TIE_ORDER',
    'ChamferAPResult', 'chamfer_ap', 'nearest_gt', 'score_order',
    'true_positives'
]
