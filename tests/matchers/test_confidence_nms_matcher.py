"""ConfidenceNMSMatcher: threshold, then suppression within a class."""
import numpy as np
from ray_scenes import BOUNDARY, DIVIDER, element_points

from projects.maprf.matchers import ConfidenceNMSMatcher
from projects.maprf.structures import LabelledRays, MapElements, MapPrediction


def test_threshold_then_nms_within_a_class():
    line = element_points(DIVIDER)
    other = element_points(BOUNDARY)
    points = np.stack([line, line + [0.0, 0.3, 0.0], line + [0.0, 3.0, 0.0],
                       line + [0.0, 0.2, 0.0], other, line])
    labels = [0, 0, 0, 2, 2, 0]
    scores = [0.6, 0.9, 0.8, 0.7, 0.2, 0.5]
    pred = MapPrediction('s/000', MapElements(labels, points, scores))
    matches = ConfidenceNMSMatcher(score_threshold=0.3, nms_distance=1.0
                                   ).match(pred, LabelledRays.empty())
    # 1 (0.9) suppresses 0 and 5 (same class, 0.3 m); 2 is 3 m away; 3 is
    # of another class; 4 is below the threshold
    assert matches.kept.tolist() == [1, 2, 3]
    np.testing.assert_allclose(matches.costs, [0.1, 0.2, 0.3])
    assert (matches.instances == 0).all() and (matches.targets == -1).all()
    none = ConfidenceNMSMatcher(score_threshold=0.95).match(
        pred, LabelledRays.empty())
    assert len(none) == 0 and none.num_predictions == 6
