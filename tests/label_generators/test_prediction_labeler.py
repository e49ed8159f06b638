"""PredictionLabeler: the matcher's kept predictions become the frame's
labels unchanged; the others do not."""
import numpy as np
import pytest
from test_nerf_labeler import OneFrame

from projects.maprf.datasets import SceneFrames
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (InstanceMatches, MapElements,
                                       MapPrediction, resample_polylines)


def test_kept_predictions_become_the_labels():
    lines = resample_polylines([np.array([[5.0, y, 0.1], [25.0, y, 0.3]])
                                for y in (-4.0, 0.0, 4.0)], 20)
    prediction = MapPrediction('s/000', MapElements([0, 1, 2], lines,
                                                    [0.9, 0.2, 0.7]))
    # predictions 0 and 2 explain 2D instances 3 and 5; 1 is dropped
    matches = InstanceMatches('s/000', 3, [0, 2], [3, 5], [3, 5], [0, 0],
                              [0.1, 0.2], [0.1, 0.1], [0.0, 0.1])
    labeler = LABEL_GENERATORS.build(
        dict(type='PredictionLabeler'),
        default_args=dict(predictions={'s/000': prediction},
                          matches={'s/000': matches},
                          provenance=dict(round=2)))
    assert not labeler.needs_nerf
    assert labeler.settings() == dict(generator='PredictionLabeler', round=2)
    labels = labeler.label_scene(SceneFrames(OneFrame(), 's', [0]))['s/000']
    assert labels.labels.tolist() == [0, 2]
    np.testing.assert_array_equal(labels.points, lines[[0, 2]])
    assert labels.scores is None
    assert labeler.stats == dict(frames=1, kept=2)

    empty = LABEL_GENERATORS.build(dict(type='PredictionLabeler'))
    with pytest.raises(ValueError, match='s/000: no predictions'):
        empty.label_scene(SceneFrames(OneFrame(), 's', [0]))
