"""The Chamfer-AP protocol: shared test vectors, hand-computed cases, the
protocol's edge cases, and agreement with the direct reference
implementation (tests/evaluation/reference_protocol.py)."""
import numpy as np
import pytest
from reference_protocol import reference_chamfer_ap

from projects.maprf.evaluation import chamfer_ap
from projects.maprf.structures import MapJSONSample, load_map_json


def sample(token, elements, scores=None):
    """elements: [(label, points)]"""
    return MapJSONSample(token, [label for label, _ in elements],
                         [np.asarray(p, float) for _, p in elements], scores)


def line(y, x0=-10.0, x1=10.0, z=0.0):
    return [[x0, y, z], [x1, y, z]]


@pytest.mark.parametrize('name, dims', [('bev', 2), ('3d', 3)])
def test_shared_vectors(metric_case, name, dims):
    pred_file, gt_file, expected = metric_case(name)
    pred, gt = load_map_json(pred_file), load_map_json(gt_file)
    result = chamfer_ap(pred.samples, gt.samples, dims=dims)
    assert result.mAP == pytest.approx(expected['mAP'], abs=1e-6)
    for name, per_threshold in expected['AP'].items():
        assert result.class_AP[name] == pytest.approx(
            expected['class_AP'][name], abs=1e-6)
        for threshold, value in per_threshold.items():
            assert result.AP[name][threshold] == pytest.approx(
                value, abs=1e-6), (name, threshold)


def test_perfect_predictions_score_one():
    gt = {'a/0': sample('a/0', [(0, line(0)), (2, line(5)), (1, [
        [0, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0], [0, 0, 0]])])}
    result = chamfer_ap(gt, gt, dims=3)
    assert result.mAP == 1.0


def test_hand_computed_thresholds():
    # A prediction 0.7 m beside the GT: CD 0.7, a TP at 1.0 and 1.5 only.
    gt = {'a/0': sample('a/0', [(0, line(0))])}
    pred = {'a/0': sample('a/0', [(0, line(0.7))])}
    result = chamfer_ap(pred, gt, dims=2)
    assert result.AP['divider'] == {'0.5': 0.0, '1.0': 1.0, '1.5': 1.0}
    assert result.class_AP['divider'] == pytest.approx(2 / 3)
    # classes without GT contribute AP 0 to the mAP
    assert result.mAP == pytest.approx(2 / 9)


def test_ranking_and_area_ap():
    # Two GT; three predictions: FP (score .9), TP (.8), TP (.7).
    # precision 0, 1/2, 2/3 at recall 0, .5, 1 -> envelope 2/3 -> AP 2/3.
    gt = {'a/0': sample('a/0', [(0, line(0)), (0, line(6))])}
    pred = {'a/0': sample('a/0', [(0, line(12)), (0, line(0.1)),
                                  (0, line(6.1))], [0.9, 0.8, 0.7])}
    result = chamfer_ap(pred, gt, dims=2)
    assert result.AP['divider']['0.5'] == pytest.approx(2 / 3)


def test_no_fallback_to_second_nearest_gt():
    # Both predictions are nearest to GT 0; the second one is a FP even
    # though GT 1 is free and within the threshold.
    gt = {'a/0': sample('a/0', [(0, line(0)), (0, line(1.2))])}
    pred = {'a/0': sample('a/0', [(0, line(0.1)), (0, line(0.5))],
                          [0.9, 0.8])}
    result = chamfer_ap(pred, gt, dims=2, thresholds=[1.0])
    # TP, FP: precision 1, 1/2 at recall .5, .5 -> AP 0.5
    assert result.AP['divider']['1.0'] == pytest.approx(0.5)


def test_zero_length_lines_never_match():
    point = [[1.0, 1.0, 0.0], [1.0, 1.0, 0.0]]
    gt = {'a/0': sample('a/0', [(0, point)])}
    result = chamfer_ap(gt, gt, dims=2)
    assert result.class_AP['divider'] == 0.0
    gt = {'a/0': sample('a/0', [(0, line(0))])}
    pred = {'a/0': sample('a/0', [(0, [[0, 0, 0], [0, 0, 0]])])}
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 0.0


def test_pairs_outside_the_buffer_never_match():
    # Short collinear pieces 1 m beyond the GT's flat cap: CD about 1.05 m
    # (< 1.5) but the flat-cap buffers do not meet.
    gt = {'a/0': sample('a/0', [(0, [[0, 0, 0], [0.1, 0, 0]])])}
    pred = {'a/0': sample('a/0', [(0, [[1.1, 0, 0], [1.2, 0, 0]])])}
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 0.0
    # the same pieces side by side are within the buffers: a TP at 1.5
    pred = {'a/0': sample('a/0', [(0, [[0, 1.0, 0], [0.1, 1.0, 0]])])}
    assert chamfer_ap(pred, gt, dims=2).AP['divider']['1.5'] == 1.0


def test_samples_without_gt_and_without_predictions():
    gt = {'a/0': sample('a/0', [(0, line(0))]), 'a/1': sample('a/1', [])}
    # a prediction where there is no GT is a FP; ranked above the TP it
    # halves the precision: AP 0.5
    pred = {'a/0': sample('a/0', [(0, line(0))], [0.5]),
            'a/1': sample('a/1', [(0, line(0))], [0.9])}
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 0.5
    # a GT sample missing from the predictions has none
    assert chamfer_ap({}, gt, dims=2).class_AP['divider'] == 0.0


def test_3d_uses_z_and_bev_ignores_it():
    gt = {'a/0': sample('a/0', [(0, line(0, z=0.0))])}
    pred = {'a/0': sample('a/0', [(0, line(0, z=1.2))])}
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 1.0
    assert chamfer_ap(pred, gt, dims=3).AP['divider'] == {
        '0.5': 0.0, '1.0': 0.0, '1.5': 1.0}


def test_tied_scores_follow_sample_then_element_order():
    # Equal scores: sample a/0's FP comes before sample a/1's TP.
    gt = {'a/0': sample('a/0', []), 'a/1': sample('a/1', [(0, line(0))])}
    pred = {'a/1': sample('a/1', [(0, line(0))], [0.5]),
            'a/0': sample('a/0', [(0, line(0))], [0.5])}
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 0.5
    gt = {'a/1': gt['a/1'], 'a/0': gt['a/0']}  # GT order decides
    assert chamfer_ap(pred, gt, dims=2).class_AP['divider'] == 1.0


def test_errors():
    gt = {'a/0': sample('a/0', [(0, line(0))])}
    with pytest.raises(ValueError, match='not in the GT'):
        chamfer_ap({'b/0': sample('b/0', [])}, gt)
    flat = {'a/0': sample('a/0', [(0, [[0, 0], [1, 0]])])}
    with pytest.raises(ValueError, match='3-D points'):
        chamfer_ap(flat, flat, dims=3)


def random_world(rng, frames, dims):
    """Random GT and noisy, partial, duplicate and false predictions, with
    zero-length lines, tiny pieces and closed rings."""
    preds, gts = {}, {}
    for f in range(frames):
        token = f'r/{f:03d}'
        gt_lines, gt_labels = [], []
        for _ in range(int(rng.integers(0, 8))):
            kind = rng.random()
            start = rng.uniform(-20, 20, size=dims)
            if kind < 0.15:  # ring
                w, h = rng.uniform(1, 5, size=2)
                ring = np.array([[0, 0], [w, 0], [w, h], [0, h], [0, 0]])
                pts = np.zeros((5, dims))
                pts[:, :2] = ring + start[:2]
            elif kind < 0.2:  # zero length or tiny
                pts = np.repeat(start[None], 2, axis=0)
                pts[1, 0] += rng.choice([0.0, 0.05])
            else:
                n = int(rng.integers(2, 12))
                pts = start + np.cumsum(rng.normal(size=(n, dims)) * 2, 0)
            gt_lines.append(pts)
            gt_labels.append(int(rng.integers(0, 3)))
        gts[token] = MapJSONSample(token, gt_labels, gt_lines)
        p_lines, p_labels = [], []
        for g, label in zip(gt_lines, gt_labels):
            for _ in range(int(rng.integers(0, 3))):
                p = g + rng.normal(size=g.shape) * rng.choice([0.05, 0.4, 1])
                if rng.random() < 0.2:
                    p = p[::-1]
                if rng.random() < 0.2 and len(p) > 2:
                    p = p[:len(p) // 2 + 1]
                p_lines.append(p)
                p_labels.append(label if rng.random() < 0.9 else
                                int(rng.integers(0, 3)))
        for _ in range(int(rng.integers(0, 3))):
            p_lines.append(rng.uniform(-20, 20, size=(3, dims)))
            p_labels.append(int(rng.integers(0, 3)))
        scores = rng.random(len(p_lines))
        if rng.random() < 0.3 and len(scores) > 1:  # ties
            scores[1] = scores[0]
        preds[token] = MapJSONSample(token, p_labels, p_lines, scores)
    return preds, gts


@pytest.mark.parametrize('seed, dims', [(0, 2), (1, 3), (2, 2)])
def test_agrees_with_reference_implementation(seed, dims):
    preds, gts = random_world(np.random.default_rng(seed), 40, dims)
    mAP, aps = reference_chamfer_ap(preds, gts, dims=dims)
    result = chamfer_ap(preds, gts, dims=dims)
    assert result.mAP == pytest.approx(mAP, abs=1e-12)
    for c, name in enumerate(('divider', 'ped_crossing', 'boundary')):
        np.testing.assert_allclose(
            [result.AP[name][t] for t in ('0.5', '1.0', '1.5')], aps[c],
            atol=1e-12)
