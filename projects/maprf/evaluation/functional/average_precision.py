"""Average precision in 'area' mode (VOC-style, as MapTR computes it)."""
import numpy as np

__all__ = ['average_precision']


def average_precision(tp_sorted: np.ndarray, num_gt: int) -> np.ndarray:
    """Area under the precision-recall curve.

    Recall is TP / num_gt and precision TP / (TP + FP) along the detections
    sorted by descending score; precision is replaced by its maximum to the
    right (the envelope) and summed over the recall steps, with recall padded
    by 0 and 1 and precision by 0 and 0. Denominators are floored at float32
    eps, so a class without GT has AP 0.

    Args:
        tp_sorted (ndarray): (T, N) bool, per threshold whether each
            detection, in descending score order, is a true positive.
        num_gt (int): GT elements of the class.

    Returns:
        ndarray: (T,) float64 AP per threshold.
    """
    tp_sorted = np.atleast_2d(tp_sorted)
    eps = np.finfo(np.float32).eps
    tp = np.cumsum(tp_sorted, axis=1, dtype=np.float64)
    fp = np.cumsum(~tp_sorted, axis=1, dtype=np.float64)
    recall = tp / max(num_gt, eps)
    precision = tp / np.maximum(tp + fp, eps)
    num = len(tp_sorted)
    mrec = np.hstack([np.zeros((num, 1)), recall, np.ones((num, 1))])
    mpre = np.hstack([np.zeros((num, 1)), precision, np.zeros((num, 1))])
    mpre = np.maximum.accumulate(mpre[:, ::-1], axis=1)[:, ::-1]
    steps = mrec[:, 1:] != mrec[:, :-1]
    return np.where(steps, (mrec[:, 1:] - mrec[:, :-1]) * mpre[:, 1:],
                    0.0).sum(axis=1)
