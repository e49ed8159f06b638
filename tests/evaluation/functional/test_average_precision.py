import numpy as np
import pytest

from projects.maprf.evaluation.functional import (average_precision,
                                                  nearest_gt, score_order,
                                                  true_positives)


def test_area_ap_hand_computed():
    # TP FP TP with 2 GT: precision 1, .5, 2/3 at recall .5, .5, 1
    # envelope 1 on [0, .5], 2/3 on [.5, 1] -> 0.5 + 1/3
    tp = np.array([[True, False, True]])
    assert average_precision(tp, 2)[0] == pytest.approx(0.5 + 1 / 3)
    assert average_precision(np.zeros((1, 0), bool), 3)[0] == 0.0
    assert average_precision(np.array([[False, False]]), 0)[0] == 0.0


def test_nearest_gt_ties_go_to_lowest_index():
    gt, d = nearest_gt(3, np.array([0, 0, 1]), np.array([5, 2, 7]),
                       np.array([0.3, 0.3, 0.9]))
    assert gt.tolist() == [2, 7, -1]
    assert d[:2].tolist() == [0.3, 0.9] and np.isinf(d[2])


def test_greedy_assignment_by_score():
    scores = np.array([0.2, 0.9, 0.5])
    assert score_order(scores).tolist() == [1, 2, 0]
    best_gt = np.array([0, 0, 1])
    best_d = np.array([0.1, 0.8, 0.4])
    tp = true_positives(scores, best_gt, best_d, np.array([0.5, 1.0]))
    # at 0.5: pred 1 fails the threshold, so pred 0 takes GT 0
    assert tp[0].tolist() == [True, False, True]
    # at 1.0: pred 1 (higher score) takes GT 0 first
    assert tp[1].tolist() == [False, True, True]
