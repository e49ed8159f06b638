"""A direct, slow implementation of the Chamfer-AP protocol, written from
the protocol's description (docs/evaluation.md) with shapely and scipy, one
sample and one pair at a time, the way MapTR's evaluation works. The tests
compare the vectorized implementation against it; ties in score are broken
in the same documented order (stable sort)."""
import numpy as np
from scipy.spatial import distance as sp_distance
from shapely.geometry import CAP_STYLE, JOIN_STYLE, LineString
from shapely.strtree import STRtree


def resample(points, num):
    line = LineString(points)
    distances = np.linspace(0, line.length, num)
    return np.array([list(line.interpolate(d).coords)
                     for d in distances]).reshape(-1, points.shape[1])


def tpfp(preds, scores, gts, threshold, dims):
    tp = np.zeros(len(preds))
    fp = np.zeros(len(preds))
    if len(gts) == 0:
        fp[:] = 1
        return tp, fp
    if len(preds) == 0:
        return tp, fp
    matrix = np.full((len(preds), len(gts)), -100.0)
    pred_buffers = [
        LineString(p[:, :2]).buffer(
            2.0, cap_style=CAP_STYLE.flat, join_style=JOIN_STYLE.mitre)
        for p in preds
    ]
    gt_buffers = [
        LineString(g[:, :2]).buffer(
            2.0, cap_style=CAP_STYLE.flat, join_style=JOIN_STYLE.mitre)
        for g in gts
    ]
    tree = STRtree(pred_buffers)
    for j, gt_buffer in enumerate(gt_buffers):
        for i in tree.query(gt_buffer):
            if pred_buffers[i].intersects(gt_buffer):
                d = sp_distance.cdist(preds[i][:, :dims], gts[j][:, :dims])
                matrix[i, j] = -(d.min(-1).mean() + d.min(-2).mean()) / 2
    best = matrix.max(axis=1)
    best_gt = matrix.argmax(axis=1)
    covered = np.zeros(len(gts), dtype=bool)
    for i in np.argsort(-scores, kind='stable'):
        if best[i] >= -threshold and not covered[best_gt[i]]:
            covered[best_gt[i]] = True
            tp[i] = 1
        else:
            fp[i] = 1
    return tp, fp


def average_precision(tp, fp, num_gt):
    eps = np.finfo(np.float32).eps
    tp, fp = np.cumsum(tp), np.cumsum(fp)
    recall = tp / np.maximum(num_gt, eps)
    precision = tp / np.maximum(tp + fp, eps)
    mrec = np.concatenate([[0], recall, [1]])
    mpre = np.concatenate([[0], precision, [0]])
    for i in range(len(mpre) - 1, 0, -1):
        mpre[i - 1] = max(mpre[i - 1], mpre[i])
    ind = np.where(mrec[1:] != mrec[:-1])[0]
    return float(np.sum((mrec[ind + 1] - mrec[ind]) * mpre[ind + 1]))


def reference_chamfer_ap(predictions, ground_truth, num_classes=3, dims=2,
                         thresholds=(0.5, 1.0, 1.5), num_sample=100):
    """Returns (mAP, ap[class][threshold index])."""
    aps = np.zeros((num_classes, len(thresholds)))
    for c in range(num_classes):
        per_sample = []
        num_gt = 0
        for token, gt in ground_truth.items():
            gts = [resample(p, num_sample) for p, label in
                   zip(gt.polylines, gt.labels) if label == c]
            num_gt += len(gts)
            pred = predictions.get(token)
            preds, scores = [], []
            if pred is not None:
                for p, label, score in zip(pred.polylines, pred.labels,
                                           pred.scores):
                    if label == c:
                        preds.append(p if len(p) == num_sample else
                                     resample(p, num_sample))
                        scores.append(score)
            per_sample.append((preds, np.array(scores), gts))
        for t, threshold in enumerate(thresholds):
            tps, fps, all_scores = [], [], []
            for preds, scores, gts in per_sample:
                tp, fp = tpfp(preds, scores, gts, threshold, dims)
                tps.append(tp)
                fps.append(fp)
                all_scores.append(scores)
            scores = np.concatenate(all_scores)
            order = np.argsort(-scores, kind='stable')
            aps[c, t] = average_precision(
                np.concatenate(tps)[order], np.concatenate(fps)[order],
                num_gt)
    return float(aps.mean(axis=1).mean()), aps
