"""The matchers' shared pieces (pure functions): the focal class cost of
scored predictions against target classes, a Hungarian assignment that
refuses NaN or infinite costs clearly, the gated matches of an
assignment, and the extra matches of targets that may explain several
predictions."""
from typing import Tuple

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..structures import InstanceMatches

__all__ = ['focal_class_cost', 'hungarian', 'gated_matches', 'shared_matches']


def focal_class_cost(scores: np.ndarray, labels: np.ndarray,
                     target_labels: np.ndarray, alpha: float = 0.25,
                     gamma: float = 2.0, eps: float = 1e-12) -> np.ndarray:
    """Sigmoid focal classification cost (MapTR's ``FocalLossCost``) of
    decoded predictions, each a class and its probability.

    A prediction's probability of its own class is its score; of any other
    class 0 (a decoded element says nothing else), which costs
    ``-alpha * log(eps)``.

    Args:
        scores (ndarray): (N,) probabilities of the predictions' classes.
        labels (ndarray): (N,) int64 the predictions' classes.
        target_labels (ndarray): (G,) int64 the targets' classes.
        alpha (float): focal alpha.
        gamma (float): focal gamma.
        eps (float): log floor.

    Returns:
        ndarray: (N, G) float64 cost, lower is a better match.
    """
    same = np.asarray(labels)[:, None] == np.asarray(target_labels)[None]
    prob = np.where(same, np.asarray(scores, np.float64)[:, None], 0.0)
    positive = -alpha * (1 - prob)**gamma * np.log(prob + eps)
    negative = -(1 - alpha) * prob**gamma * np.log(1 - prob + eps)
    return positive - negative


def hungarian(cost: np.ndarray,
              where: str) -> Tuple[np.ndarray, np.ndarray]:
    """The one-to-one assignment of least total cost (rows to columns).

    Args:
        cost (ndarray): (N, G) float costs.
        where (str): what is matched, for the error message (e.g. the
            frame's token and the matcher).

    Returns:
        tuple: ``rows`` and ``cols`` (min(N, G),) int64, rows ascending.

    Raises:
        ValueError: a cost is NaN or infinite (NaN predictions or rays),
            naming ``where`` and how many.
    """
    cost = np.asarray(cost, np.float64)
    bad = ~np.isfinite(cost)
    if bad.any():
        raise ValueError(
            f'{where}: {int(bad.sum())} of the {cost.size} matching costs '
            'are NaN or infinite; are the predictions or rays NaN?')
    if cost.size == 0:
        empty = np.zeros(0, np.int64)
        return empty, empty
    rows, cols = linear_sum_assignment(cost)
    return rows.astype(np.int64), cols.astype(np.int64)


def gated_matches(token: str, num_predictions: int, candidates: np.ndarray,
                  class_cost: np.ndarray, geometric_cost: np.ndarray,
                  orders: np.ndarray, targets: np.ndarray,
                  instances: np.ndarray, geometric_weight: float,
                  max_geometric_cost: float,
                  matcher: str) -> InstanceMatches:
    """The Hungarian assignment of candidates to targets on
    ``class_cost + geometric_weight * geometric_cost``, keeping the pairs
    whose geometric cost is at most ``max_geometric_cost``.

    Args:
        token (str): the frame's token.
        num_predictions (int): the frame's predicted elements.
        candidates (ndarray): (N,) the candidates' indices among them.
        class_cost (ndarray): (N, G) weighted class costs.
        geometric_cost (ndarray): (N, G) unweighted geometric costs,
            metres.
        orders (ndarray): (N, G) the targets' best equivalent orders.
        targets (ndarray): (G,) the targets' ids (as the matches report
            them).
        instances (ndarray): (G,) their 2D instance ids (``NO_INSTANCE``
            where targets are not 2D instances).
        geometric_weight (float): weight of the geometric cost.
        max_geometric_cost (float): the gate, metres.
        matcher (str): the matcher's name, for errors.

    Returns:
        InstanceMatches
    """
    weighted = geometric_weight * geometric_cost
    rows, cols = hungarian(class_cost + weighted, f'{token} ({matcher})')
    keep = geometric_cost[rows, cols] <= max_geometric_cost
    rows, cols = rows[keep], cols[keep]
    return InstanceMatches(
        token, num_predictions, candidates[rows], instances[cols],
        targets[cols], orders[rows, cols],
        class_cost[rows, cols] + weighted[rows, cols],
        class_cost[rows, cols], weighted[rows, cols])


def shared_matches(geometric_cost: np.ndarray, allowed: np.ndarray,
                   assigned: np.ndarray,
                   max_geometric_cost: float) -> Tuple[np.ndarray, np.ndarray]:
    """Matches beside a one-to-one assignment, for targets that may explain
    several predictions (a 2D instance whose rays show several map
    elements, e.g. a road-boundary ring clipped into pieces).

    Every candidate the assignment left out goes to its geometrically
    cheapest allowed target, if that cost is within the gate.

    Args:
        geometric_cost (ndarray): (N, G) unweighted geometric costs,
            metres.
        allowed (ndarray): (N, G) bool, the pairs that may be shared
            (e.g. a shared class on both sides).
        assigned (ndarray): (K,) int64 the candidates (rows) the
            assignment kept.
        max_geometric_cost (float): the gate, metres.

    Returns:
        tuple: ``rows`` and ``cols`` (E,) int64 of the extra pairs, rows
        ascending and none of them in ``assigned``.
    """
    cost = np.where(allowed, geometric_cost, np.inf)
    cost[np.asarray(assigned, np.int64)] = np.inf
    if cost.size == 0:
        empty = np.zeros(0, np.int64)
        return empty, empty
    cols = cost.argmin(1)
    rows = np.flatnonzero(cost[np.arange(len(cost)), cols]
                          <= max_geometric_cost)
    return rows.astype(np.int64), cols[rows].astype(np.int64)
