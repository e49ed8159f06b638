"""Map elements and polylines: the one home of all polyline code."""
from .bev_raster import rasterize_bev
from .clip import clip_polyline
from .labelled_rays import LabelledRays
from .labels2d import (MAX_INSTANCE, NO_CLASS, NO_INSTANCE,
                       labels2d_file_names)
from .map_elements import MAP_CLASSES, MapElements
from .map_json import (MapJSON, MapJSONError, MapJSONSample, dump_map_json,
                       load_map_json)
from .map_prediction import MapPrediction
from .map_sample import MapSample
from .offset import offset_polyline
from .permutation import permutation_indices, permute_points
from .resample import (densify_polyline, pad_polylines, polyline_lengths,
                       resample_polylines)

__all__ = [
    'clip_polyline', 'LabelledRays', 'MAX_INSTANCE', 'NO_CLASS',
    'NO_INSTANCE', 'labels2d_file_names', 'MAP_CLASSES', 'MapElements', 'MapPrediction',
    'MapSample', 'MapJSON', 'MapJSONError', 'MapJSONSample', 'dump_map_json',
    'load_map_json', 'permutation_indices', 'permute_points', 'pad_polylines',
    'polyline_lengths', 'resample_polylines', 'densify_polyline',
    'offset_polyline', 'rasterize_bev'
]
