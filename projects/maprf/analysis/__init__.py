"""Analysis: what may read or rebuild the 3D GT to measure labels and
labelers: the true ground surface of a scene, the label diagnosis's
distances and stages, the oracle round (a self-training round on the GT
elements) and the plane angles auxiliary frames give GT segments. No
module of the package imports this one, the package's own ``__init__``
included, so no training path loads it; the analysis tools
(``tools/label_diagnosis.py``, ``tools/ipm_bounds.py``,
``tools/nerf_oracle.py``, ``tools/parallax.py``) import it by name
(``tests/test_import_layers.py``)."""
from .label_diagnosis import (band_means, distance_to_polylines,
                              instance_lift_errors, offset_residuals,
                              ray_lift_errors)
from .label_stages import (BANDS, LIFT_FIELDS, by_scene, diagnose, lift_scenes,
                           ray_figures)
from .oracle_round import (OracleRound, gt_predictions, keep_rates,
                           write_conditions)
from .parallax import segment_parallax
from .true_surface import scene_true_surface, true_points

__all__ = ['BANDS', 'LIFT_FIELDS', 'OracleRound', 'band_means', 'by_scene',
           'diagnose', 'distance_to_polylines', 'gt_predictions',
           'instance_lift_errors', 'keep_rates', 'lift_scenes',
           'offset_residuals',
           'ray_figures', 'ray_lift_errors', 'scene_true_surface',
           'segment_parallax', 'true_points', 'write_conditions']
