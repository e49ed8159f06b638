import numpy as np
import pytest
from mmengine.logging import MMLogger

from projects.maprf.evaluation import ChamferAPMetric
from projects.maprf.registry import METRICS
from projects.maprf.structures import (MapElements, MapJSONSample,
                                       MapPrediction, dump_map_json,
                                       load_map_json)


@pytest.fixture
def gt_file(tmp_path):
    points = np.array([[[-10, 0, 0], [10, 0, 0.5]], [[-10, 5, 0], [10, 5,
                                                                   0.]]])
    path = str(tmp_path / 'gt' / 'val.json')
    dump_map_json(path, [
        MapJSONSample('s/000', [0, 2], list(points)),
        MapJSONSample('s/001', [], [])
    ], with_scores=False)
    return path, points


def test_metric_from_registry_reports_bev_and_3d(tmp_path, gt_file):
    path, points = gt_file
    MMLogger.get_instance('test_metric')
    out = str(tmp_path / 'preds.json')
    metric = METRICS.build(
        dict(type='ChamferAPMetric', gt_file=path, prediction_file=out))
    shifted = points.copy()
    shifted[0, :, 2] += 1.2  # 1.2 m off in z: a TP in BEV, not at 1.0 in 3D
    metric.process({}, [
        MapPrediction('s/000', MapElements([0, 2], shifted, [0.9, 0.8])),
        MapPrediction('s/001', MapElements.empty(2, 3, with_scores=True)),
    ])
    results = metric.compute_metrics(metric.results)
    assert results['bev/mAP'] == pytest.approx((1 + 0 + 1) / 3)
    assert results['3d/divider_AP'] == pytest.approx(1 / 3)
    assert results['3d/boundary_AP'] == 1.0
    written = load_map_json(out)
    assert list(written.samples) == ['s/000', 's/001']
    assert written.samples['s/000'].scores.tolist() == [0.9, 0.8]


def test_metric_rejects_other_outputs(gt_file):
    metric = ChamferAPMetric(gt_file=gt_file[0], dims=2)
    with pytest.raises(TypeError, match='MapPrediction'):
        metric.process({}, [dict(token='s/000')])
    with pytest.raises(ValueError, match='dims'):
        ChamferAPMetric(gt_file=gt_file[0], dims=4)
