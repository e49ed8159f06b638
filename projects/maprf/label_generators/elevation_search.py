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
        size = np.bincount(groups, minlength=num_groups)
        hits = hits.reshape(num, num_groups)
        inside = inside.reshape(num, num_groups)
        enough = inside >= min_inside * size[None]
        return np.where(enough, hits / np.maximum(inside, 1), 0.0)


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
    """How far the ground tilted across the drive (``z += s y``) rises
    under each ray: ``s`` times the lateral coordinate ``y`` of the ray's
    hit, found by casting again onto the tilted ground (``iterations``
    times; the hit moves little for slopes of a few per cent).

    Args:
        ground (GroundModel): the frame's ground model.
        origins (ndarray): (R, 3) ray origins, ego frame, metres.
        directions (ndarray): (R, 3) unit directions.
        slopes (ndarray): (C,) candidate cross slopes (rise per metre to
            the left).
        iterations (int): casts onto the tilted ground.

    Returns:
        ndarray: (C, R) rises, metres (those of the last hit where a ray
        misses the tilted ground).
    """
    points, hit = ground.cast(origins, directions, np.zeros(1))
    lateral = np.where(hit[0], points[0, :, 1], 0.0)[None]
    lateral = np.repeat(lateral, len(slopes), 0)
    for _ in range(iterations):
        points, hit = ground.cast(origins, directions,
                                  slopes[:, None] * lateral)
        lateral = np.where(hit, points[..., 1], lateral)
    return slopes[:, None] * lateral


def search_cross_slope(ground: GroundModel, origins: np.ndarray,
                       directions: np.ndarray, instances: np.ndarray,
                       views: ReprojectionConsistency, slopes: np.ndarray,
                       prior_weight: float, max_rays: int) -> float:
    """The frame's cross slope: the candidate whose tilted ground makes
    the instances' points most consistent with the neighbours' labels (the
    mean over the instances the neighbours see), less ``prior_weight``
    per unit of |slope|; 0 where nothing is seen.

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

    Returns:
        float: the slope.
    """
    ids, groups = np.unique(instances, return_inverse=True)
    if not len(ids) or not views:
        return 0.0
    index = _subset(groups, len(ids), max_rays)
    o, d, g = origins[index], directions[index], groups[index]
    points, valid = ground.cast(o, d, slope_lifts(ground, o, d, slopes))
    score = views.score(points, valid, instances[index], g, len(ids))
    seen = score.max(axis=0) > 0
    if not seen.any():
        return 0.0
    total = score[:, seen].mean(axis=1) - prior_weight * np.abs(slopes)
    return float(_best(slopes[:, None], total[:, None])[0])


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
