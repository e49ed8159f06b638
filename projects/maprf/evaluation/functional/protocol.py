"""Chamfer-distance AP of vectorized maps (the MapTR / MapTRv2 / MapQR
protocol), pure numpy and shapely.

Per class: GT polylines resampled to ``num_sample`` points by XY arc length
(z interpolated), predictions likewise unless they have exactly
``num_sample`` points (MapTRv2); Chamfer distance over ``dims`` coordinates;
pairs whose XY buffers (flat caps, mitre joins, half-width
``buffer_width``) do not intersect never match; greedy assignment in
descending score order to the nearest GT; AP in 'area' mode per threshold;
class AP the mean over thresholds and mAP the mean over all classes (a
class without GT counts as 0).

Tied scores are ordered by sample (the order of the GT samples), then by the
element's position in its sample; see ``docs/evaluation.md``.

Only pairs that could matter are measured: a pair whose bounding boxes, or
whose cheaper lower bound, already exceed the largest threshold cannot be a
prediction's match at any threshold, so it is skipped (this changes no
result).
"""
from dataclasses import dataclass, field
from typing import Dict, Mapping, Sequence

import numpy as np

from ...structures import MAP_CLASSES, MapJSONSample, resample_polylines
from .average_precision import average_precision
from .buffer_overlap import buffers_intersect, interior_points
from .chamfer_distance import (bounding_boxes, chamfer_distance_pairs,
                               chamfer_lower_bound)
from .tpfp import nearest_gt, score_order, true_positives

__all__ = ['ChamferAPResult', 'chamfer_ap', 'TIE_ORDER']

#: Same-sample pairs per chunk (keeps temporaries small).
_PAIR_CHUNK = 8192

TIE_ORDER = ('stable: by GT sample order, then element order within a '
             'sample')


@dataclass
class ChamferAPResult:
    """Chamfer AP of one evaluation.

    Attributes:
        mAP (float): mean of the class APs over all classes.
        AP (dict): ``AP[class][threshold]`` with thresholds as strings
            (``'0.5'``).
        class_AP (dict): ``class_AP[class]``, the mean over thresholds.
        counts (dict): ``counts[class] = {'gt': n, 'pred': n}``.
        settings (dict): the protocol settings used.
    """

    mAP: float
    AP: Dict[str, Dict[str, float]]
    class_AP: Dict[str, float]
    counts: Dict[str, Dict[str, int]]
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The result as the JSON object ``tools/eval_map.py`` writes."""
        return dict(mAP=self.mAP, AP=self.AP, class_AP=self.class_AP,
                    counts=self.counts, settings=self.settings)


@dataclass
class _Elements:
    """One class's elements over all samples, resampled."""
    points: np.ndarray  # (N, num_sample, dims)
    sample: np.ndarray  # (N,) sample ids, non-decreasing
    scores: np.ndarray  # (N,)


def _flatten(samples, tokens):
    """Elements of the given tokens, in token order.

    Returns labels (N,), polylines (N arrays (V_i, D), or None if there are
    none), sample ids (N,) and scores (N,).
    """
    labels, polylines, sample_ids, scores = [], [], [], []
    for i, token in enumerate(tokens):
        sample = samples.get(token)
        if sample is None or len(sample) == 0:
            continue
        labels.append(sample.labels)
        polylines.extend(sample.polylines)
        sample_ids.append(np.full(len(sample), i))
        scores.append(sample.scores)
    if not labels:
        return (np.zeros(0, np.int64), None, np.zeros(0, np.int64),
                np.zeros(0))
    return (np.concatenate(labels), polylines, np.concatenate(sample_ids),
            np.concatenate(scores))


def _resample(polylines, num_sample, keep_exact, dims):
    """Resamples ``polylines`` to (N, num_sample, dims); with ``keep_exact``
    those that already have ``num_sample`` vertices are kept as they are."""
    if polylines is None:
        return np.zeros((0, num_sample, dims))
    available = polylines[0].shape[1]
    if available < dims:
        raise ValueError(f'{dims}-D evaluation needs {dims}-D points, got '
                         f'{available}-D')
    out = np.empty((len(polylines), num_sample, available))
    exact = np.array([keep_exact and len(p) == num_sample for p in polylines],
                     dtype=bool)
    if exact.any():
        out[exact] = np.stack([polylines[i] for i in np.flatnonzero(exact)])
    if (~exact).any():
        out[~exact] = resample_polylines(
            [polylines[i] for i in np.flatnonzero(~exact)], num_sample)
    return out[..., :dims]


def _same_sample_pairs(pred_sample, gt_sample, num_samples):
    """All (prediction, GT) index pairs within the same sample."""
    gt_count = np.bincount(gt_sample, minlength=num_samples)
    gt_start = np.concatenate([[0], np.cumsum(gt_count)[:-1]])
    per_pred = gt_count[pred_sample]
    pred_index = np.repeat(np.arange(len(pred_sample)), per_pred)
    block_start = np.repeat(np.cumsum(per_pred) - per_pred, per_pred)
    gt_index = (np.repeat(gt_start[pred_sample], per_pred) +
                np.arange(len(pred_index)) - block_start)
    return pred_index, gt_index


def _measured_pairs(pred, gt, p, g, boxes, interior, max_threshold):
    """Chamfer distance of pairs that pass the cheap bounds, and the closest
    approach of their interior points (for the buffer test)."""
    (pred_box, gt_box), (pred_ok, gt_ok) = boxes, interior
    gap = np.maximum(pred_box[p, 0] - gt_box[g, 1], 0) + np.maximum(
        gt_box[g, 0] - pred_box[p, 1], 0)
    keep = np.sqrt((gap * gap).sum(-1)) <= max_threshold
    p, g = p[keep], g[keep]
    keep = chamfer_lower_bound(pred.points[p], gt.points[g], pred_box[p],
                               gt_box[g]) <= max_threshold
    p, g = p[keep], g[keep]
    distance, closest = chamfer_distance_pairs(pred.points[p], gt.points[g],
                                               pred_ok[p], gt_ok[g])
    keep = distance <= max_threshold
    return p[keep], g[keep], distance[keep], closest[keep]


def _candidate_pairs(pred, gt, num_samples, max_threshold, buffer_width):
    """Pairs that can be a prediction's match: same sample, Chamfer
    distance <= the largest threshold, intersecting buffers.

    Returns (pred_index, gt_index, distance) of those pairs.
    """
    p_all, g_all = _same_sample_pairs(pred.sample, gt.sample, num_samples)
    boxes = bounding_boxes(pred.points), bounding_boxes(gt.points)
    interior = (interior_points(pred.points, buffer_width),
                interior_points(gt.points, buffer_width))
    parts = [
        _measured_pairs(pred, gt, p_all[s:s + _PAIR_CHUNK],
                        g_all[s:s + _PAIR_CHUNK], boxes, interior,
                        max_threshold)
        for s in range(0, len(p_all), _PAIR_CHUNK)
    ]
    if not parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    p, g, distance, closest = (np.concatenate(x) for x in zip(*parts))
    keep = buffers_intersect(pred.points, gt.points, p, g, buffer_width,
                             sure=closest <= buffer_width)
    return p[keep], g[keep], distance[keep]


def chamfer_ap(predictions: Mapping[str, MapJSONSample],
               ground_truth: Mapping[str, MapJSONSample],
               classes: Sequence[str] = MAP_CLASSES,
               dims: int = 2,
               thresholds: Sequence[float] = (0.5, 1.0, 1.5),
               num_sample: int = 100,
               buffer_width: float = 2.0) -> ChamferAPResult:
    """Chamfer-distance AP of predictions against GT.

    Args:
        predictions (Mapping[str, MapJSONSample]): by token; scores used for
            ranking. A GT token without predictions has none.
        ground_truth (Mapping[str, MapJSONSample]): by token; its order is the
            sample order (tie order).
        classes (Sequence[str]): class names, indexed by label id.
        dims (int): 2 (BEV: x, y) or 3 (x, y, z).
        thresholds (Sequence[float]): Chamfer distance thresholds, metres.
        num_sample (int): points each polyline is resampled to.
        buffer_width (float): half-width of the pre-filter buffers, metres.

    Returns:
        ChamferAPResult

    Raises:
        ValueError: predictions name tokens that the GT does not have, or
            ``dims`` exceeds the points' dimensions.
    """
    if dims not in (2, 3):
        raise ValueError(f'dims must be 2 or 3, got {dims}')
    unknown = [t for t in predictions if t not in ground_truth]
    if unknown:
        raise ValueError(
            f'{len(unknown)} predicted tokens are not in the GT, e.g. '
            f'{unknown[:3]}: predictions and GT of different splits?')
    thresholds = np.asarray(sorted(float(t) for t in thresholds))
    tokens = list(ground_truth)
    p_labels, p_lines, p_sample, p_scores = _flatten(predictions, tokens)
    g_labels, g_lines, g_sample, _ = _flatten(ground_truth, tokens)
    p_points = _resample(p_lines, num_sample, True, dims)
    g_points = _resample(g_lines, num_sample, False, dims)

    ap, class_ap, counts = {}, {}, {}
    for c, name in enumerate(classes):
        pm, gm = p_labels == c, g_labels == c
        pred = _Elements(p_points[pm], p_sample[pm], p_scores[pm])
        gt = _Elements(g_points[gm], g_sample[gm], None)
        p, g, distance = _candidate_pairs(pred, gt, len(tokens),
                                          thresholds.max(), buffer_width)
        best_gt, best_distance = nearest_gt(len(pred.sample), p, g, distance)
        tp = true_positives(pred.scores, best_gt, best_distance, thresholds)
        values = average_precision(tp[:, score_order(pred.scores)],
                                   int(gm.sum()))
        ap[name] = {str(t): float(v) for t, v in zip(thresholds, values)}
        class_ap[name] = float(values.mean())
        counts[name] = dict(gt=int(gm.sum()), pred=int(pm.sum()))
    settings = dict(
        dims=dims,
        thresholds=[float(t) for t in thresholds],
        num_sample=num_sample,
        buffer_width=buffer_width,
        classes=list(classes),
        ap_mode='area',
        tie_order=TIE_ORDER,
        num_samples=len(tokens))
    return ChamferAPResult(
        float(np.mean(list(class_ap.values()))), ap, class_ap, counts,
        settings)
