"""Map elements and polylines: the one home of all polyline code."""
from .auxiliary_views import AuxiliaryViews
from .bev_raster import rasterize_bev
from .clip import clip_polyline
from .ground_truth import (GT_FOLDER, GT_MARKER, GTAccessError,
                           check_gt_access, is_gt_path)
from .instance_matches import InstanceMatches
from .label_provenance import (IDENTITY_KEYS, data_identity,
                               provenance_mismatches, weak_label_problem)
from .labelled_rays import LabelledRays
from .labels2d import MAX_INSTANCE, NO_CLASS, NO_INSTANCE, labels2d_file_names
from .map_elements import MAP_CLASSES, MapElements
from .map_json import (MapJSON, MapJSONError, MapJSONSample, dump_map_json,
                       load_map_json)
from .map_prediction import MapPrediction
from .map_sample import MapSample
from .offset import offset_polyline
from .permutation import permutation_indices, permute_points
from .polyline_coordinates import polyline_coordinates
from .prediction_file import dump_predictions, features_file, load_predictions
from .ray_renderings import RayRenderings
from .resample import (densify_polyline, pad_polylines, polyline_lengths,
                       resample_polylines)
from .shapely_parts import line_parts, polygon_parts, union_rings

__all__ = [
    'AuxiliaryViews', 'check_gt_access', 'clip_polyline', 'densify_polyline',
    'data_identity', 'dump_map_json', 'dump_predictions', 'features_file',
    'GT_FOLDER', 'GT_MARKER', 'GTAccessError', 'IDENTITY_KEYS',
    'InstanceMatches', 'is_gt_path', 'LabelledRays', 'labels2d_file_names',
    'line_parts', 'load_map_json', 'load_predictions', 'MAP_CLASSES',
    'MapElements', 'MapJSON', 'MapJSONError', 'MapJSONSample', 'MapPrediction',
    'MapSample',
    'MAX_INSTANCE', 'NO_CLASS', 'NO_INSTANCE', 'offset_polyline',
    'pad_polylines', 'permutation_indices', 'permute_points',
    'polygon_parts', 'polyline_coordinates', 'polyline_lengths',
    'provenance_mismatches', 'rasterize_bev', 'RayRenderings',
    'resample_polylines', 'union_rings', 'weak_label_problem'
]
