"""How well map elements agree with a frame's 2D instances seen from
several views (the frame itself and its auxiliary frames), and the rigid
offset of each element that agrees best: the geometry that the MC-NeRF's
multi-view training is meant to find, computed directly.

A view is one frame's set of cameras. For every 2D instance and camera
that sees it, the distance transform of its mask gives each pixel's
distance to the instance's nearest labelled pixel (instance ids are
scene-wide, so one id names one element in every view). An element's
point is *visible* in a view when it projects, in front of the camera and
within ``max_range``, inside a camera of that view that sees the
element's instance; its error there is the least such distance over those
cameras, in radians (label pixels over the labels' focal length: the same
angle is a larger miss far away, and labels of any resolution compare),
and ``rho(e) = e^2 / (e^2 + sigma^2)`` makes it robust (a visible point
that leaves every image costs 1). The element's *support
cost* in a view is the mean of ``rho`` over its visible points; its cost
is the mean over the views that see at least ``min_visible`` of its
points. An element on its instance's pixels in every view costs 0.

The frame's own view fixes an element up to a move along its rays (the
depth); the auxiliary views, from other camera centres, fix the depth
where their rays cross the frame's at an angle (docs/self_training.md,
"Multi-view fitting"). :func:`fit_offsets` searches the offset on a
coarse-to-fine grid around the element (a grid, not a gradient: the cost
is flat along the depth where the views do not tell it, and a grid finds
the global minimum of its box), ``sigma`` halving with the step from
level to level (a coarse step must not miss a basin narrower than
itself), with a small quadratic prior on the offset so that a flat cost
keeps the element where it was.

Inputs are 2D labels, calibration and poses, never a 3D map.
"""
from dataclasses import dataclass
from typing import Sequence

import cv2
import numpy as np
import torch

from ..geometry import project_points

__all__ = ['InstanceViews', 'offset_grid', 'support_costs', 'visible_points',
           'anchor_costs', 'fit_offsets']


@dataclass
class InstanceViews:
    """The distance maps of a frame's 2D instances in V views of C cameras
    each, with the cameras; poses in the frame's ego frame (metres).

    Attributes:
        instances (ndarray): (K,) int64 instance ids, ascending.
        labels (ndarray): (K,) int64 each instance's class (the majority of
            its pixels').
        slots (ndarray): (K, V, C) int64 the map of instance k in camera c
            of view v in ``maps``, -1 where that camera does not see it.
        maps (Tensor): (M, H, W) float32 distance to the instance's nearest
            labelled pixel, label pixels (OpenCV's 3 x 3 approximation,
            within 5 %; padded with ``inf`` to the
            largest camera).
        cam2ref (Tensor): (V, C, 4, 4) float64 camera to the frame's ego
            frame.
        intrinsics (Tensor): (V, C, 3, 3) float64 the 2D labels'
            intrinsics.
        sizes (Tensor): (V, C, 2) float64 the 2D labels' (width, height).
        focal (Tensor): (V, C) float64 the 2D labels' focal lengths,
            pixels (the mean of fx and fy).
    """

    instances: np.ndarray
    labels: np.ndarray
    slots: np.ndarray
    maps: torch.Tensor
    cam2ref: torch.Tensor
    intrinsics: torch.Tensor
    sizes: torch.Tensor
    focal: torch.Tensor

    def __len__(self) -> int:
        return len(self.instances)

    @classmethod
    def from_samples(cls, samples: Sequence[dict]) -> 'InstanceViews':
        """The views of a frame and its auxiliary frames.

        Args:
            samples (Sequence[dict]): the frame, then its auxiliary frames
                (sample contract, 2D labels loaded; one camera rig).

        Raises:
            ValueError: the frames have different numbers of cameras.
        """
        cameras = {len(s['cams']) for s in samples}
        if len(cameras) != 1:
            raise ValueError(f'{samples[0]["token"]}: its auxiliary frames '
                             f'have other numbers of cameras {cameras}')
        num_cams = cameras.pop()
        shapes = [labels['instance'].shape for s in samples
                  for labels in s['labels2d']]
        height = max(h for h, _ in shapes)
        width = max(w for _, w in shapes)
        world2ref = np.linalg.inv(np.asarray(samples[0]['ego2global'],
                                             np.float64))
        found, maps, votes = [], [], {}
        cam2ref, intrinsics, sizes = [], [], []
        for v, sample in enumerate(samples):
            ego2ref = world2ref @ np.asarray(sample['ego2global'], np.float64)
            for c, (cam, labels) in enumerate(zip(sample['cams'],
                                                  sample['labels2d'])):
                cam2ref.append(ego2ref @ np.asarray(cam['cam2ego'],
                                                    np.float64))
                intrinsics.append(np.asarray(cam.get('label_K', cam['K']),
                                             np.float64))
                instance = labels['instance']
                sizes.append((instance.shape[1], instance.shape[0]))
                ids, counts = np.unique(instance[instance > 0],
                                        return_counts=True)
                for k, count in zip(ids.tolist(), counts.tolist()):
                    mask = instance == k
                    classes = np.bincount(labels['semantic'][mask])
                    votes[k] = votes.get(k, 0) + np.pad(
                        classes, (0, 256 - len(classes)))
                    far = np.full((height, width), np.inf, np.float32)
                    far[:mask.shape[0], :mask.shape[1]] = (
                        cv2.distanceTransform((~mask).astype(np.uint8),
                                              cv2.DIST_L2, 3))
                    found.append((k, v, c))
                    maps.append(far)
        instances = np.array(sorted(votes), np.int64)
        slots = np.full((len(instances), len(samples), num_cams), -1,
                        np.int64)
        for m, (k, v, c) in enumerate(found):
            slots[np.searchsorted(instances, k), v, c] = m
        labels = np.array([votes[k].argmax() for k in instances.tolist()],
                          np.int64)
        views = len(samples)
        intrinsics = np.stack(intrinsics)
        return cls(instances, labels, slots,
                   torch.from_numpy(np.stack(maps)) if maps else
                   torch.zeros(0, height, width),
                   torch.from_numpy(np.stack(cam2ref)).reshape(
                       views, num_cams, 4, 4),
                   torch.from_numpy(intrinsics).reshape(views, num_cams, 3, 3),
                   torch.tensor(sizes, dtype=torch.float64).reshape(
                       views, num_cams, 2),
                   torch.from_numpy(0.5 * (intrinsics[:, 0, 0]
                                           + intrinsics[:, 1, 1])).reshape(
                                               views, num_cams))

    def rows(self, instances: np.ndarray) -> np.ndarray:
        """(N,) the row of each instance id, -1 where the frame's views
        have none."""
        instances = np.asarray(instances, np.int64)
        if not len(self.instances):
            return np.full(len(instances), -1, np.int64)
        at = np.clip(np.searchsorted(self.instances, instances), 0,
                     len(self.instances) - 1)
        return np.where(self.instances[at] == instances, at, -1)

    def errors(self, points: torch.Tensor, row: int,
               max_range: float = 60.0) -> torch.Tensor:
        """Each point's error in each view (see the module's description).

        Args:
            points (Tensor): (..., 3) float64 points, the frame's ego
                frame, metres.
            row (int): their instance's row.
            max_range (float): farthest visible depth, metres.

        Returns:
            Tensor: (V, ...) float32 radians (label pixels over the focal
            length), ``inf`` where no camera of the view that sees the
            instance sees the point.
        """
        shape = points.shape[:-1]
        flat = points.reshape(-1, 3)
        views = self.slots.shape[1]
        out = torch.full((views, len(flat)), np.inf)
        # the J (view, camera) pairs that see the instance
        seen_in, cams = np.nonzero(self.slots[row] >= 0)
        if not len(seen_in):
            return out.reshape((views, ) + shape)
        # all of them at once: (J, Q) for the Q points
        uv, depth = project_points(flat[None], self.intrinsics[seen_in, cams],
                                   self.cam2ref[seen_in, cams])
        col, line = uv[..., 0].round(), uv[..., 1].round()
        size = self.sizes[seen_in, cams]  # (J, 2) width, height
        inside = ((depth > 0.1) & (depth <= max_range) & (col >= 0)
                  & (col < size[:, :1]) & (line >= 0)
                  & (line < size[:, 1:]))
        height, width = self.maps.shape[1:]
        slots = torch.from_numpy(self.slots[row, seen_in, cams])
        pixel = torch.where(inside, line * width + col, 0).long()
        value = self.maps.reshape(len(self.maps), -1)[slots[:, None], pixel]
        value = torch.where(inside, value / self.focal[seen_in, cams].float()[
            :, None], np.inf)
        for v in np.unique(seen_in):
            out[v] = value[torch.from_numpy(seen_in == v)].amin(0)
        return out.reshape((views, ) + shape)

    def coverage(self, points: np.ndarray, row: int, view: int = 0,
                 tolerance: float = 0.01, max_range: float = 60.0) -> float:
        """The share of an instance's labelled pixels in one view that
        elements (their projected polylines, ``tolerance`` wide on each
        side) cover: what the support cost does not see, an element set
        that explains only part of its instance.

        Args:
            points (ndarray): (N, Q, 3) the elements, densely sampled, the
                frame's ego frame, metres.
            row (int): the instance's row.
            view (int): the view (0: the frame's own).
            tolerance (float): radians (at least a label pixel).
            max_range (float): farthest depth drawn, metres.

        Returns:
            float: in [0, 1]; 0 where the view has none of its pixels.
        """
        covered = total = 0
        flat = torch.from_numpy(np.asarray(points, np.float64).reshape(-1, 3))
        for c in np.flatnonzero(self.slots[row, view] >= 0):
            width, height = (int(v) for v in self.sizes[view, c].tolist())
            mine = (self.maps[self.slots[row, view, c]][:height, :width]
                    == 0).numpy()
            uv, depth = project_points(flat, self.intrinsics[view, c],
                                       self.cam2ref[view, c])
            uv = uv.numpy().clip(-1e4, 1e4).round().astype(np.int32)
            ok = ((depth > 0.1) & (depth <= max_range)).numpy()
            uv, ok = uv.reshape(len(points), -1, 2), ok.reshape(len(points),
                                                                -1)
            drawn = np.zeros((height, width), np.uint8)
            width_px = 2 * max(1, round(tolerance * float(
                self.focal[view, c]))) + 1
            for line, seen in zip(uv, ok):
                # the runs of consecutive points in front of the camera
                cuts = np.flatnonzero(np.diff(seen.astype(np.int8))) + 1
                for run, good in zip(np.split(line, cuts),
                                     np.split(seen, cuts)):
                    if good[0]:
                        cv2.polylines(drawn, [run], False, 1, width_px)
            covered += int((mine & (drawn > 0)).sum())
            total += int(mine.sum())
        return covered / total if total else 0.0


def offset_grid(xy_range: float, xy_step: float, z_range: float,
                z_step: float) -> torch.Tensor:
    """(S, 3) float64 offsets on a grid through 0 (x and y alike),
    metres."""
    def axis(extent, step):
        if extent <= 0 or step <= 0:
            return torch.zeros(1, dtype=torch.float64)
        count = int(np.floor(extent / step + 1e-9))
        return torch.arange(-count, count + 1, dtype=torch.float64) * step

    xy, z = axis(xy_range, xy_step), axis(z_range, z_step)
    return torch.cartesian_prod(xy, xy, z)


def support_costs(points: torch.Tensor, rows: np.ndarray,
                  views: InstanceViews, visible: torch.Tensor,
                  sigma: float = 0.0075, max_range: float = 60.0
                  ) -> torch.Tensor:
    """The support cost of candidate positions of elements (see the
    module's description).

    Args:
        points (Tensor): (N, S, P, 3) float64 S candidate positions of each
            element, the frame's ego frame, metres.
        rows (ndarray): (N,) each element's instance row in ``views``
            (>= 0).
        views (InstanceViews): the frame's views.
        visible (Tensor): (N, V, P) bool, the points that count in each
            view (:func:`visible_points`; candidates keep the element's
            visibility).
        sigma (float): the robust error's scale, radians (0.0075: 2
            pixels of the default world's labels).
        max_range (float): see :meth:`InstanceViews.errors`, metres.

    Returns:
        Tensor: (N, S) float64 costs in [0, 1]; 1 where no view counts.
    """
    num, count = points.shape[:2]
    out = torch.ones(num, count, dtype=torch.float64)
    for n in range(num):
        counted = visible[n].any(-1)  # (V,)
        if not counted.any():
            continue
        error = views.errors(points[n], int(rows[n]), max_range)[counted]
        rho = torch.where(torch.isfinite(error),
                          error.square() / (error.square() + sigma**2), 1.0)
        seen = visible[n][counted][:, None].to(rho.dtype)  # (V', 1, P)
        out[n] = ((rho * seen).sum(-1) / seen.sum(-1)).mean(0).double()
    return out


def visible_points(points: torch.Tensor, rows: np.ndarray,
                   views: InstanceViews, min_visible: float = 0.25,
                   max_range: float = 60.0) -> torch.Tensor:
    """(N, V, P) bool: the points of each element each view sees, in
    views that see at least ``min_visible`` of them (others all False).

    Args:
        points (Tensor): (N, P, 3) float64 the elements, metres.
        rows (ndarray): (N,) their instance rows (>= 0).
        views (InstanceViews): the frame's views.
        min_visible (float): share of an element's points.
        max_range (float): metres.
    """
    num, num_points = points.shape[:2]
    out = torch.zeros(num, views.slots.shape[1], num_points, dtype=torch.bool)
    for n in range(num):
        seen = torch.isfinite(views.errors(points[n], int(rows[n]),
                                           max_range))
        enough = seen.sum(-1) >= max(min_visible * num_points, 1)
        out[n] = seen & enough[:, None]
    return out


def anchor_costs(points: torch.Tensor, anchors, sigma: float = 0.5,
                 max_anchors: int = 256) -> torch.Tensor:
    """(N, S) the mean robust distance of candidate points from anchor
    points of their element (e.g. its instance's IPM points), 0 where an
    element has none.

    Args:
        points (Tensor): (N, S, P, 3) float64 candidates, metres.
        anchors (Sequence[Tensor]): N tensors (M_n, 3) float64, metres.
        sigma (float): the robust distance's scale, metres.
        max_anchors (int): anchors used per element (evenly spaced).
    """
    num, count, num_points = points.shape[:3]
    out = torch.zeros(num, count, dtype=torch.float64)
    for n, anchor in enumerate(anchors):
        if not len(anchor):
            continue
        if len(anchor) > max_anchors:
            anchor = anchor[torch.linspace(0, len(anchor) - 1,
                                           max_anchors).long()]
        near = torch.cdist(points[n].reshape(-1, 3), anchor,
                           compute_mode='donot_use_mm_for_euclid_dist'
                           ).min(-1).values.reshape(count, num_points)
        out[n] = (near.square() / (near.square() + sigma**2)).mean(-1)
    return out


def fit_offsets(points: torch.Tensor, rows: np.ndarray, views: InstanceViews,
                xy_range: float = 2.4, xy_step: float = 0.6,
                z_range: float = 1.2, z_step: float = 0.4,
                levels: int = 3, prior_weight: float = 0.005,
                sigma: float = 0.0075, min_visible: float = 0.25,
                max_range: float = 60.0, anchors=None,
                anchor_weight: float = 0.0, anchor_sigma: float = 0.5):
    """The rigid offset of each element that its views support best:
    the grid ``offset_grid(xy_range, xy_step, z_range, z_step)``, then
    ``levels - 1`` finer grids (half the step, one step around the best),
    each candidate costing its :func:`support_costs` plus ``prior_weight
    * |offset|^2`` plus ``anchor_weight`` times its :func:`anchor_costs`.

    Args:
        points (Tensor): (N, P, 3) float64 the elements, the frame's ego
            frame, metres.
        rows (ndarray): (N,) each element's instance row (>= 0).
        views (InstanceViews): the frame's views.
        xy_range (float): the first grid's extent in x and y, metres.
        xy_step (float): its step in x and y, metres.
        z_range (float): its extent in z, metres.
        z_step (float): its step in z, metres.
        levels (int): grids searched, >= 1.
        prior_weight (float): the offset's prior, per square metre.
        sigma (float): see :func:`support_costs`, radians: the last
            level's; each coarser level doubles it.
        min_visible (float): see :func:`visible_points`.
        max_range (float): see :meth:`InstanceViews.errors`, metres.
        anchors (Sequence[Tensor], optional): N tensors (M_n, 3) float64,
            points each element should lie near (its instance's IPM
            points), the frame's ego frame, metres.
        anchor_weight (float): weight of :func:`anchor_costs` (0: none).
        anchor_sigma (float): its robust scale, metres.

    Returns:
        tuple: ``offsets`` (N, 3) float64 metres, ``costs`` (N,) the best
        candidates' support costs and ``start_costs`` (N,) the elements'
        own (offset 0).
    """
    num = len(points)
    if not num:
        empty = torch.zeros(0, dtype=torch.float64)
        return torch.zeros(0, 3, dtype=torch.float64), empty, empty
    visible = visible_points(points, rows, views, min_visible, max_range)
    start = support_costs(points[:, None], rows, views, visible, sigma,
                          max_range)[:, 0]
    best = torch.zeros(num, 3, dtype=torch.float64)
    found = start
    grid = offset_grid(xy_range, xy_step, z_range, z_step)
    for level in range(levels):
        candidates = best[:, None] + grid[None]  # (N, S, 3)
        moved = points[:, None] + candidates[:, :, None]
        cost = support_costs(moved, rows, views, visible,
                             sigma * 2**(levels - 1 - level), max_range)
        total = cost + prior_weight * candidates.square().sum(-1)
        if anchors is not None and anchor_weight:
            total = total + anchor_weight * anchor_costs(moved, anchors,
                                                         anchor_sigma)
        pick = total.argmin(1)
        best = candidates[torch.arange(num), pick]
        found = cost[torch.arange(num), pick]
        xy_step, z_step = xy_step / 2, z_step / 2
        grid = offset_grid(2 * xy_step, xy_step, 2 * z_step, z_step)
    return best, found, start
