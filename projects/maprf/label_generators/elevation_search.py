"""The ground corrections of IPM found by cross-frame reprojection
consistency (paper, Sec. III-A): a cross slope per frame, then an
elevation per instance.

Pixels are cast onto the ground model changed by a candidate; the points
are carried through the poses into the neighbouring frames and projected
into their cameras, and a candidate scores the fraction that lands on the
same instance's labelled pixels there (instance ids are scene-wide), less
a prior per unit of the correction.

- :func:`search_cross_slope`: the ground tilted across the drive, ``z +=
  s y`` (``y`` the ego frame's lateral coordinate), one slope ``s`` for all
  instances of a frame (the poses give the drive's own roll, but a road
  can slope, or be crowned, away from the lane the car is on). Lines
  parallel to the drive cannot show it (their image is the same for any
  height); lines across the road and curves can.
- :func:`search_elevations`: each instance's own rise above that ground.

All instances of a frame are searched at once: one cast of every candidate
and ray per stage and one projection per neighbouring camera.
"""
from typing import Optional, Sequence

import cv2
import numpy as np
import torch

from ..geometry import project_points
from .ground_model import GroundModel

__all__ = ['ReprojectionConsistency', 'search_cross_slope',
           'search_elevations', 'slope_lifts']


class ReprojectionConsistency:
    """The neighbouring frames' cameras and (dilated) instance masks, for
    scoring candidate points of a frame.

    Args:
        sample (dict): the frame (sample contract).
        neighbours (Sequence[dict]): its neighbouring frames, 2D labels
            loaded; their cameras' ``label_K`` (or ``K``) project into the
            labels.
        dilate (int): each instance is grown by this many pixels into the
            background.
    """

    def __init__(self, sample: dict, neighbours: Sequence[dict],
                 dilate: int):
        self.views = []
        kernel = np.ones((2 * dilate + 1, 2 * dilate + 1), np.uint8)
        for other in neighbours:
            # carries points from this frame's ego frame into the other's
            ego2ego = (np.linalg.inv(np.asarray(other['ego2global'],
                                                np.float64)) @
                       np.asarray(sample['ego2global'], np.float64))
            for cam, labels in zip(other['cams'], other['labels2d']):
                mask = labels['instance']
                if dilate:
                    grown = cv2.dilate(mask.astype(np.float32),
                                       kernel).astype(np.int64)
                    mask = np.where(mask > 0, mask, grown)
                K = np.asarray(cam.get('label_K', cam['K']), np.float64)
                self.views.append((torch.from_numpy(ego2ego),
                                   torch.from_numpy(K),
                                   torch.from_numpy(np.asarray(
                                       cam['cam2ego'], np.float64)), mask))

    def __bool__(self) -> bool:
        return bool(self.views)

    def score(self, points: np.ndarray, valid: np.ndarray,
              instances: np.ndarray, groups: np.ndarray, num_groups: int,
              min_inside: float = 0.25) -> np.ndarray:
        """Per candidate and group, the fraction of the group's points that
        land on their instance's pixels, among those that land inside a
        neighbouring image (over all views).

        Args:
            points (ndarray): (C, R, 3) candidate points, ego frame.
            valid (ndarray): (C, R) bool, points that exist.
            instances (ndarray): (R,) instance id of each ray.
            groups (ndarray): (R,) group index of each ray, < num_groups.
            num_groups (int): G.
            min_inside (float): 0 where the views together see fewer than
                ``min_inside`` x the group's rays.

        Returns:
            ndarray: (C, G) scores in [0, 1].
        """
        hits, inside = self.counts(points, valid, instances, groups,
                                   num_groups)
        return self.fractions(hits, inside, groups, num_groups, min_inside)

    @staticmethod
    def fractions(hits: np.ndarray, inside: np.ndarray, groups: np.ndarray,
                  num_groups: int, min_inside: float = 0.25) -> np.ndarray:
        """:meth:`score` from :meth:`counts` (arguments as there)."""
        size = np.bincount(groups, minlength=num_groups)
        enough = inside >= min_inside * size[None]
        return np.where(enough, hits / np.maximum(inside, 1), 0.0)

    def counts(self, points: np.ndarray, valid: np.ndarray,
               instances: np.ndarray, groups: np.ndarray, num_groups: int):
        """Per candidate and group, how many of the group's points land on
        their instance's pixels and how many land inside a neighbouring
        image, summed over the views (arguments as :meth:`score`).

        Returns:
            tuple: ``hits`` and ``inside``, (C, G) each.
        """
        num = points.shape[0]
        cells = (np.arange(num)[:, None] * num_groups + groups[None]).ravel()
        hits = np.zeros(num * num_groups)
        inside = np.zeros(num * num_groups)
        flat = torch.from_numpy(points.reshape(-1, 3))
        for ego2ego, K, cam2ego, mask in self.views:
            moved = flat @ ego2ego[:3, :3].T + ego2ego[:3, 3]
            uv, depth = project_points(moved, K, cam2ego)
            uv = np.round(uv.numpy()).astype(np.int64)
            depth = depth.numpy()
            h, w = mask.shape
            ok = (valid.ravel() & (depth > 0.1) & (uv[:, 0] >= 0)
                  & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h))
            hit = np.zeros(len(ok), dtype=bool)
            hit[ok] = (mask[uv[ok, 1], uv[ok, 0]]
                       == np.broadcast_to(instances, (num, len(instances))
                                          ).ravel()[ok])
            hits += np.bincount(cells, hit, num * num_groups)
            inside += np.bincount(cells, ok, num * num_groups)
        return (hits.reshape(num, num_groups),
                inside.reshape(num, num_groups))


def _subset(groups: np.ndarray, num_groups: int, max_rays: int):
    """At most ``max_rays`` evenly spaced rays of each group (indices)."""
    keep = []
    for g in range(num_groups):
        members = np.flatnonzero(groups == g)
        if len(members) > max_rays:
            members = members[np.linspace(0, len(members) - 1,
                                          max_rays).astype(int)]
        keep.append(members)
    return np.concatenate(keep)


def _best(candidates: np.ndarray, score: np.ndarray) -> np.ndarray:
    """(G,) the median of each group's top-scoring candidates; candidates
    and score are (C, G)."""
    top = score >= score.max(axis=0, keepdims=True) - 1e-9
    return np.ma.median(np.ma.masked_array(candidates, ~top),
                        axis=0).filled(0.0)


def slope_lifts(ground: GroundModel, origins: np.ndarray,
                directions: np.ndarray, slopes: np.ndarray,
                iterations: int = 2) -> np.ndarray:
    """How far the ground tilted across the drive rises under each ray:
    the slope of the ray's side times the lateral coordinate ``y`` of its
    hit (``z += s y``), found by casting again onto the tilted ground
    (``iterations`` times; the hit moves little for slopes of a few per
    cent).

    Args:
        ground (GroundModel): the frame's ground model.
        origins (ndarray): (R, 3) ray origins, ego frame, metres.
        directions (ndarray): (R, 3) unit directions.
        slopes (ndarray): (C,) candidate cross slopes (rise per metre to
            the left), or (C, 2) one per side: to the right of the ego
            (``y < 0``) and to its left, so that a road can fall away on
            both sides (a crown).
        iterations (int): casts onto the tilted ground.

    Returns:
        ndarray: (C, R) rises, metres (those of the last hit where a ray
        misses the tilted ground).
    """
    slopes = np.asarray(slopes, np.float64)
    if slopes.ndim == 1:
        slopes = np.repeat(slopes[:, None], 2, 1)
    points, hit = ground.cast(origins, directions, np.zeros(1))
    lateral = np.where(hit[0], points[0, :, 1], 0.0)[None]
    lateral = np.repeat(lateral, len(slopes), 0)

    def rise(y):
        return np.where(y < 0, slopes[:, :1], slopes[:, 1:]) * y

    for _ in range(iterations):
        points, hit = ground.cast(origins, directions, rise(lateral))
        lateral = np.where(hit, points[..., 1], lateral)
    return rise(lateral)


def search_cross_slope(ground: GroundModel, origins: np.ndarray,
                       directions: np.ndarray, instances: np.ndarray,
                       views: ReprojectionConsistency, slopes: np.ndarray,
                       prior_weight: float, max_rays: int,
                       sides: int = 1) -> np.ndarray:
    """The frame's cross slope: the candidate whose tilted ground makes
    the instances' points most consistent with the neighbours' labels (the
    mean over the instances the neighbours see), less ``prior_weight``
    per unit of |slope|; 0 where nothing is seen. With ``sides=2`` each
    side of the ego gets its own slope, scored on the instances' rays that
    meet the untilted ground on that side (a ray's rise depends only on its
    own side's slope, so both are found in one pass over the candidates).

    Two slopes that make a trough (both sides rising away from the ego:
    the left one above the right one) give way to the single slope: roads
    are crowned or tilted, and a trough is how two slopes, searched before
    the instances' elevations, would take the height of an instance raised
    above the ground model (a crossing on a crest ahead).

    Args:
        ground (GroundModel): the frame's ground model.
        origins (ndarray): (M, 3) ray origins, ego frame, metres.
        directions (ndarray): (M, 3) unit directions.
        instances (ndarray): (M,) instance ids.
        views (ReprojectionConsistency): the neighbours' views.
        slopes (ndarray): (C,) candidate slopes, rise per metre to the
            left.
        prior_weight (float): mean consistency given up per unit of
            |slope|.
        max_rays (int): rays per instance used.
        sides (int): 1 (one slope) or 2 (one per side).

    Returns:
        ndarray: (2,) the slopes to the right of the ego (``y < 0``) and to
        its left (equal with ``sides=1``).
    """
    if sides not in (1, 2):
        raise ValueError(f'sides must be 1 or 2, got {sides}')
    ids, groups = np.unique(instances, return_inverse=True)
    if not len(ids) or not views:
        return np.zeros(2)
    index = _subset(groups, len(ids), max_rays)
    o, d, g = origins[index], directions[index], groups[index]
    points, valid = ground.cast(o, d, slope_lifts(ground, o, d, slopes))
    # the instances' halves on either side of the ego (one half for sides=1)
    on_left = np.zeros(len(g), int)
    if sides == 2:
        flat, hit = ground.cast(o, d, np.zeros(1))
        on_left = (hit[0] & (flat[0, :, 1] >= 0)).astype(int)
    pairs, keys = np.unique(g * 2 + on_left, return_inverse=True)
    hits, inside = views.counts(points, valid, instances[index], keys,
                                len(pairs))

    def best_of(score, mine):
        mine = mine & (score.max(axis=0) > 0)
        if not mine.any():
            return 0.0
        total = score[:, mine].mean(axis=1) - prior_weight * np.abs(slopes)
        return float(_best(slopes[:, None], total[:, None])[0])

    whole = np.stack([np.bincount(pairs // 2, row, len(ids))
                      for row in np.concatenate([hits, inside])])
    one = best_of(views.fractions(whole[:len(slopes)], whole[len(slopes):],
                                  g, len(ids)), np.ones(len(ids), bool))
    if sides == 1:
        return np.array([one, one])
    halves = views.fractions(hits, inside, keys, len(pairs))
    right = best_of(halves, pairs % 2 == 0)
    left = best_of(halves, pairs % 2 == 1)
    # a trough (both sides rising away from the ego) is no road's profile
    return np.array([right, left] if left <= right else [one, one])


def search_elevations(ground: GroundModel, origins: np.ndarray,
                      directions: np.ndarray, instances: np.ndarray,
                      views: ReprojectionConsistency, coarse: np.ndarray,
                      fine: np.ndarray, search_range: float,
                      prior_weight: float, max_rays: int,
                      base: Optional[np.ndarray] = None) -> np.ndarray:
    """The elevation of every ray's instance above its ground model.

    Args:
        ground (GroundModel): the frame's ground model.
        origins (ndarray): (M, 3) ray origins, ego frame, metres.
        directions (ndarray): (M, 3) unit directions.
        instances (ndarray): (M,) instance ids.
        views (ReprojectionConsistency): the neighbours' views.
        coarse (ndarray): (C,) coarse candidate elevations, metres.
        fine (ndarray): (F,) offsets tried around each coarse best,
            metres.
        search_range (float): candidates beyond +-search_range are not
            tried, metres.
        prior_weight (float): score given up per metre of |elevation|.
        max_rays (int): rays per instance used in the search.
        base (ndarray, optional): (M,) a rise of the ground model under
            each ray the elevations add to (e.g. :func:`slope_lifts`),
            metres.

    Returns:
        ndarray: (M,) elevations above ``base``, metres; 0 for instances
        the neighbours never see.
    """
    ids, groups = np.unique(instances, return_inverse=True)
    if not len(ids) or not views:
        return np.zeros(len(instances))
    index = _subset(groups, len(ids), max_rays)
    o, d, g = origins[index], directions[index], groups[index]
    under = 0.0 if base is None else base[index][None]
    best = np.zeros(len(ids))
    searching = np.ones(len(ids), dtype=bool)
    stages = (np.broadcast_to(coarse[:, None], (len(coarse), len(ids))),
              None)
    for candidates in stages:
        if candidates is None:
            candidates = best[None] + fine[:, None]
        allowed = np.abs(candidates) <= search_range + 1e-9
        points, valid = ground.cast(
            o, d, np.where(allowed, candidates, 0.0)[:, g] + under)
        score = views.score(points, valid, instances[index], g, len(ids))
        seen = np.where(allowed, score, 0.0).max(axis=0) > 0
        searching &= seen  # a stage nobody sees ends the search there
        score = np.where(allowed, score - prior_weight * np.abs(candidates),
                         -np.inf)
        best = np.where(searching, _best(candidates, score), best)
    return best[groups]
