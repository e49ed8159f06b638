"""True and false positives of one class, at several thresholds at once.

The protocol (MapTR): in each sample, predictions are visited by descending
score; each looks only at its nearest GT (smallest Chamfer distance among
the pairs whose buffers intersect; the lowest GT index on ties). It is a
true positive if that distance is at most the threshold and the GT is still
free, which it then takes; otherwise a false positive. There is no fallback
to the second-nearest GT.

Because a prediction's nearest GT does not depend on the threshold, the
visit reduces to: among the predictions whose nearest GT is g and whose
distance passes the threshold, the first in score order is the true
positive. That is computed for all samples and thresholds at once.
"""
import numpy as np

__all__ = ['score_order', 'nearest_gt', 'true_positives']


def score_order(scores: np.ndarray) -> np.ndarray:
    """Indices by descending score; ties keep their input order (stable).

    Args:
        scores (ndarray): (N,) float.

    Returns:
        ndarray: (N,) int64 permutation.
    """
    return np.argsort(-np.asarray(scores, dtype=np.float64), kind='stable')


def nearest_gt(num_pred: int, pred_index: np.ndarray, gt_index: np.ndarray,
               distance: np.ndarray):
    """Each prediction's nearest GT among candidate pairs.

    Args:
        num_pred (int): N, the predictions.
        pred_index (ndarray): (K,) int, prediction of each candidate pair.
        gt_index (ndarray): (K,) int, GT of each candidate pair.
        distance (ndarray): (K,) Chamfer distance of each pair, metres.

    Returns:
        tuple: ``gt`` (N,) int64, the nearest GT (-1 if none), and
        ``distance`` (N,) float64 (inf if none). Ties go to the lowest GT
        index.
    """
    best_gt = np.full(num_pred, -1, dtype=np.int64)
    best_distance = np.full(num_pred, np.inf)
    if len(pred_index):
        order = np.lexsort((gt_index, distance, pred_index))
        first = np.ones(len(order), dtype=bool)
        first[1:] = pred_index[order[1:]] != pred_index[order[:-1]]
        chosen = order[first]
        best_gt[pred_index[chosen]] = gt_index[chosen]
        best_distance[pred_index[chosen]] = distance[chosen]
    return best_gt, best_distance


def true_positives(scores: np.ndarray, best_gt: np.ndarray,
                   best_distance: np.ndarray,
                   thresholds: np.ndarray) -> np.ndarray:
    """True positives of the greedy assignment.

    GT indices must be unique across samples (a GT belongs to one sample),
    and predictions of one sample must keep their relative order, so the
    stable score order over all predictions is each sample's visit order.

    Args:
        scores (ndarray): (N,) prediction scores.
        best_gt (ndarray): (N,) nearest GT of each prediction, -1 if none.
        best_distance (ndarray): (N,) its Chamfer distance, metres.
        thresholds (ndarray): (T,) distance thresholds, metres.

    Returns:
        ndarray: (T, N) bool, True where a prediction is a true positive.
    """
    rank = np.empty(len(scores), dtype=np.int64)
    rank[score_order(scores)] = np.arange(len(scores))
    tp = np.zeros((len(thresholds), len(scores)), dtype=bool)
    for t, threshold in enumerate(thresholds):
        candidates = np.flatnonzero((best_gt >= 0) &
                                    (best_distance <= threshold))
        order = candidates[np.lexsort((rank[candidates],
                                       best_gt[candidates]))]
        first = np.ones(len(order), dtype=bool)
        first[1:] = best_gt[order[1:]] != best_gt[order[:-1]]
        tp[t, order[first]] = True
    return tp
