"""Analysis: what may read or rebuild the 3D GT to measure labels and
labelers (the true ground surface of a scene, the label diagnosis's
distances). No module of the package imports this one, the package's own
``__init__`` included, so no training path loads it; the analysis tools
(``tools/label_diagnosis.py``, ``tools/ipm_bounds.py``) import it by name
(``tests/test_import_layers.py``)."""
from .label_diagnosis import (band_means, distance_to_polylines,
                              instance_lift_errors, offset_residuals,
                              ray_lift_errors)
from .true_surface import scene_true_surface, true_points

__all__ = ['band_means', 'distance_to_polylines', 'instance_lift_errors',
           'offset_residuals', 'ray_lift_errors', 'scene_true_surface',
           'true_points']
