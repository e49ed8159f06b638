import numpy as np
import pytest

from projects.maprf.evaluation import format_distance_table
from projects.maprf.evaluation.functional import (element_distances,
                                                  nearest_distances)
from projects.maprf.structures import MapJSONSample


def _line(y, z=0.0, x0=-10.0, x1=10.0):
    return np.array([[x0, y, z], [x1, y, z]])


def test_nearest_distances_take_the_nearest_of_the_same_class():
    a = np.stack([_line(0.0), _line(5.0)])[:, :, :2]
    b = np.stack([_line(0.3), _line(4.0), _line(5.0)])[:, :, :2]
    a_to_b, b_to_a = nearest_distances(np.array([0, 1]), a,
                                       np.array([0, 0, 2]), b)
    # parallel lines of equal extent: the Chamfer distance is their gap
    np.testing.assert_allclose(a_to_b, [0.3, np.inf])
    np.testing.assert_allclose(b_to_a, [0.3, 4.0, np.inf])


def test_element_distances_count_every_gt_sample_and_the_score_threshold():
    gt = {'s/0': MapJSONSample('s/0', [0, 2], [_line(0.0), _line(8.0)]),
          's/1': MapJSONSample('s/1', [0], [_line(2.0)])}
    pred = {'s/0': MapJSONSample('s/0', [0, 0, 2],
                                 [_line(0.2, z=0.4), _line(3.0), _line(8.0)],
                                 [0.9, 0.2, 0.5])}
    d = element_distances(pred, gt, dims=3, num_sample=20)
    np.testing.assert_allclose(np.sort(d.to_gt['divider']),
                               [np.hypot(0.2, 0.4), 3.0])
    np.testing.assert_allclose(d.to_gt['boundary'], [0.0], atol=1e-12)
    # s/1 has no prediction: its divider is not covered
    np.testing.assert_allclose(d.from_gt['divider'],
                               [np.hypot(0.2, 0.4), np.inf])
    bev = element_distances(pred, gt, dims=2, num_sample=20, min_score=0.3)
    np.testing.assert_allclose(bev.to_gt['divider'], [0.2])
    s = bev.summary((0.5, 1.0))
    assert s['divider'] == dict(elements=1, gts=2, median=pytest.approx(0.2),
                                within={'0.5': 1.0, '1.0': 1.0},
                                covered={'0.5': 0.5, '1.0': 0.5})
    assert s['ped_crossing']['median'] is None
    table = format_distance_table(bev, (0.5, 1.0))
    assert 'divider' in table and '50%' in table


def test_element_distances_refuse_missing_coordinates():
    gt = {'s/0': MapJSONSample('s/0', [0], [_line(0.0)[:, :2]])}
    with pytest.raises(ValueError, match='s/0'):
        element_distances(gt, gt, dims=3)
