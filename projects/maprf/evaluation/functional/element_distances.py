"""How far map elements are from the GT, beside AP: each element's Chamfer
distance to the nearest GT element of its class in its sample (how
precise a prediction or label set is), and each GT element's distance to
the nearest of them (how much of the map it covers). Scores play no part;
a score threshold chooses the elements first. Pure numpy."""
from dataclasses import dataclass
from typing import Dict, Mapping, Sequence

import numpy as np

from ...structures import MAP_CLASSES, MapJSONSample, resample_polylines
from .chamfer_distance import chamfer_distance_pairs

__all__ = ['ElementDistances', 'nearest_distances', 'element_distances']


def nearest_distances(a_labels: np.ndarray, a_points: np.ndarray,
                      b_labels: np.ndarray, b_points: np.ndarray):
    """Each element's Chamfer distance to the nearest element of the
    other set of its class (one sample; the distance is symmetric, so each
    same-class pair is measured once for both).

    Args:
        a_labels (ndarray): (Na,) int class ids.
        a_points (ndarray): (Na, S, D) points, metres.
        b_labels (ndarray): (Nb,) int class ids.
        b_points (ndarray): (Nb, T, D) points, metres (same frame).

    Returns:
        tuple: (Na,) and (Nb,) float64 metres, ``a`` to ``b`` and ``b`` to
        ``a``; inf where the other set has no element of that class.
    """
    a_out = np.full(len(a_labels), np.inf)
    b_out = np.full(len(b_labels), np.inf)
    ia, ib = np.nonzero(a_labels[:, None] == b_labels[None, :])
    if len(ia):
        distances = chamfer_distance_pairs(a_points[ia], b_points[ib])
        np.minimum.at(a_out, ia, distances)
        np.minimum.at(b_out, ib, distances)
    return a_out, b_out


@dataclass
class ElementDistances:
    """Per class, the nearest same-class distances of a set's elements to
    the GT (``to_gt``) and of the GT elements to the set (``from_gt``),
    metres (inf: no element of the class in that sample).

    Attributes:
        to_gt (dict): class name -> (N_c,) float64.
        from_gt (dict): class name -> (G_c,) float64.
        settings (dict): dims, num_sample, min_score.
    """

    to_gt: Dict[str, np.ndarray]
    from_gt: Dict[str, np.ndarray]
    settings: dict

    def summary(self, thresholds: Sequence[float] = (0.5, 1.0, 1.5)
                ) -> Dict[str, dict]:
        """Per class: ``elements`` and ``gts`` (counts), ``median`` (of
        ``to_gt``, metres; None without elements), ``within`` (share of
        the elements within each threshold of a GT element),
        ``covered`` (share of the GT elements within each threshold of an
        element; None without GT)."""
        def shares(values):
            if not len(values):
                return None
            return {str(t): float(np.mean(values <= t)) for t in thresholds}

        return {name: dict(
            elements=int(len(self.to_gt[name])),
            gts=int(len(self.from_gt[name])),
            median=(float(np.median(self.to_gt[name]))
                    if len(self.to_gt[name]) else None),
            within=shares(self.to_gt[name]),
            covered=shares(self.from_gt[name])) for name in self.to_gt}


def _resampled(sample: MapJSONSample, keep, num_sample, dims):
    polylines = [p for p, k in zip(sample.polylines, keep) if k]
    if not polylines:
        return np.zeros((0, num_sample, dims))
    return resample_polylines(polylines, num_sample)[..., :dims]


def element_distances(elements: Mapping[str, MapJSONSample],
                      gt: Mapping[str, MapJSONSample],
                      classes: Sequence[str] = MAP_CLASSES, dims: int = 3,
                      num_sample: int = 100,
                      min_score: float = 0.0) -> ElementDistances:
    """The distances of a prediction or label set to the GT, every GT
    sample (a sample the set lacks has no elements).

    Args:
        elements (Mapping): token -> the set's sample.
        gt (Mapping): token -> the GT sample.
        classes (Sequence[str]): class names (label ids index into them).
        dims (int): 2 (BEV, x and y) or 3.
        num_sample (int): points each polyline is resampled to (by XY arc
            length, as the AP protocol does).
        min_score (float): elements with a lower score are left out.

    Returns:
        ElementDistances

    Raises:
        ValueError: points with fewer than ``dims`` coordinates (naming
            the sample).
    """
    to_gt = {c: [] for c in classes}
    from_gt = {c: [] for c in classes}
    for token, truth in gt.items():
        mine = elements.get(token)
        for sample in (truth, mine):
            if sample is not None and sample.polylines and (
                    sample.polylines[0].shape[1] < dims):
                raise ValueError(f'{token}: {dims}-D distances need '
                                 f'{dims}-D points')
        g_points = _resampled(truth, [True] * len(truth), num_sample, dims)
        if mine is None:
            labels = np.zeros(0, np.int64)
            points = np.zeros((0, num_sample, dims))
        else:
            keep = mine.scores >= min_score
            labels, points = mine.labels[keep], _resampled(
                mine, keep, num_sample, dims)
        near, far = nearest_distances(labels, points, truth.labels,
                                      g_points)
        for c, name in enumerate(classes):
            to_gt[name].append(near[labels == c])
            from_gt[name].append(far[truth.labels == c])
    return ElementDistances(
        {c: np.concatenate(v) for c, v in to_gt.items()},
        {c: np.concatenate(v) for c, v in from_gt.items()},
        dict(dims=dims, num_sample=num_sample, min_score=min_score))
