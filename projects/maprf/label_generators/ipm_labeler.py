"""IPMLabeler: weak 3D labels from 2D labels by inverse perspective
mapping (paper, Sec. III-A).

The ray of every labelled pixel (from K, cam2ego and the ego pose) is
intersected with a ground model:

- mode ``flat``: the ground plane ``z = ground_height`` of the ego frame;
- mode ``elevation``: a ground model per instance, raised or lowered by the
  instance's elevation h_k. With ``surface='plane'`` the model is the
  horizontal plane ``z = ground_height + h_k`` of the ego frame (the
  paper's per-instance elevation); with ``surface='trajectory'`` (the
  default) it is the drive's own ground, known from the poses
  (:func:`.trajectory_surface`), raised by h_k, so an instance follows the
  road's grade, crests, sags and banking.

h_k is the elevation at which the instance's points, carried through the
poses into the neighbouring frames (default -2 s and +2 s) and projected
into their cameras, land best on that instance's labelled pixels there
(cross-frame reprojection consistency; instance ids are the same in every
frame), less ``prior_weight`` per metre of |h_k|: consistency cannot tell
heights apart for a line parallel to the drive, which projects onto the
same image line from every height, so weak evidence leaves the ground
model as it is. The search is coarse to fine, each stage one cast of all
candidates and rays together and one projection per neighbouring camera.
Points are then grouped by instance and
fitted into polylines (:mod:`.polyline_fitting`).

Inputs are 2D labels, calibration and poses only: nothing here reads a 3D
map.
"""
from typing import Dict, Iterable, Iterator, Optional, Sequence, Tuple

import cv2
import numpy as np
import torch
from tqdm import tqdm

from ..geometry import (HeightField, intersect_rays_height_field,
                        intersect_rays_plane, project_points,
                        rays_from_pixels)
from ..registry import LABEL_GENERATORS
from ..structures import NO_CLASS, MapElements
from .polyline_fitting import fit_instances
from .trajectory_surface import trajectory_surface

__all__ = ['IPMLabeler', 'GroundModel', 'labelled_rays']


def labelled_rays(sample: dict):
    """The rays of all labelled pixels of a frame (a class and an instance
id other than 0).

    Args:
        sample (dict): the frame (sample contract, 2D labels loaded).

    Returns:
        tuple: ``origins`` (M, 3) and unit ``directions`` (M, 3), ego
        frame, metres; ``classes`` (M,) and ``instances`` (M,) int64.
    """
    origins, directions, classes, instances = [], [], [], []
    for cam, labels in zip(sample['cams'], sample['labels2d']):
        rows, cols = np.nonzero((labels['semantic'] != NO_CLASS)
                                & (labels['instance'] > 0))
        if not len(rows):
            continue
        uv = torch.from_numpy(np.stack([cols, rows], 1).astype(np.float64))
        o, d = rays_from_pixels(uv, torch.from_numpy(cam['K']),
                                torch.from_numpy(cam['cam2ego']))
        origins.append(o.numpy())
        directions.append(d.numpy())
        classes.append(labels['semantic'][rows, cols].astype(np.int64))
        instances.append(labels['instance'][rows, cols].astype(np.int64))
    if not origins:
        empty = np.zeros((0, 3))
        return empty, empty, np.zeros(0, np.int64), np.zeros(0, np.int64)
    return (np.concatenate(origins), np.concatenate(directions),
            np.concatenate(classes), np.concatenate(instances))


class GroundModel:
    """Where a frame's rays meet its ground model raised by given
    elevations: the plane ``z = base_height`` of the ego frame, or a height
    field (world frame) when one is given.

    Args:
        ego2global (ndarray): (4, 4) the frame's pose.
        base_height (float): the ground plane's z, ego frame, metres.
        field (HeightField, optional): the ground, world frame.
        max_distance (float): farther intersections are misses, metres.
    """

    def __init__(self, ego2global, base_height, field=None,
                 max_distance=60.0):
        self.pose = ego2global
        self.base = base_height
        self.field = field
        self.max_distance = max_distance

    def cast(self, origins, directions, elevations):
        """Points (C, R, 3) (ego frame) where rays (R, 3) (ego frame) meet
        the ground raised by each elevation (C,), and (C, R) whether they do
        within ``max_distance``."""
        num, count = len(elevations), len(origins)
        o = np.repeat(np.asarray(origins)[None], num, axis=0)
        d = np.repeat(np.asarray(directions)[None], num, axis=0)
        lift = np.asarray(elevations, np.float64)[:, None]
        if self.field is None:
            t, hit = intersect_rays_plane(
                torch.from_numpy(o), torch.from_numpy(d),
                torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64),
                torch.from_numpy(self.base + np.repeat(lift, count, 1)))
            t, hit = t.numpy(), hit.numpy()
        else:  # lower the rays instead of raising the surface
            rotation, shift = self.pose[:3, :3], self.pose[:3, 3]
            world_o = o @ rotation.T + shift
            world_o = world_o - np.concatenate(
                [np.zeros((num, 1, 2)), lift[..., None]], -1)
            world_d = d @ rotation.T
            t, hit = intersect_rays_height_field(
                torch.from_numpy(world_o.reshape(-1, 3)),
                torch.from_numpy(world_d.reshape(-1, 3)), self.field,
                self.max_distance, num_steps=64, num_refine=8)
            t, hit = (t.numpy().reshape(num, count),
                      hit.numpy().reshape(num, count))
        hit &= t <= self.max_distance
        t = np.where(hit, t, 0.0)
        return o + d * t[..., None], hit


class _Views:
    """The neighbouring frames' cameras and dilated instance masks, for
    scoring candidate points (ego frame of the labelled frame)."""

    def __init__(self, sample, neighbours, dilate):
        self.views = []
        kernel = np.ones((2 * dilate + 1, 2 * dilate + 1), np.uint8)
        for other in neighbours:
            # carries points from this frame's ego frame into the other's
            ego2ego = np.linalg.inv(other['ego2global']) @ sample['ego2global']
            for cam, labels in zip(other['cams'], other['labels2d']):
                mask = labels['instance']
                if dilate:  # grow each instance into the background
                    grown = cv2.dilate(mask.astype(np.float32),
                                       kernel).astype(np.int64)
                    mask = np.where(mask > 0, mask, grown)
                self.views.append((ego2ego, cam['K'], cam['cam2ego'], mask))

    def consistency(self, points, valid, instance, min_inside=0.25):
        """(C,) the fraction of the candidate points (C, R, 3) that land on
        ``instance``'s pixels, among those that land inside a neighbouring
        image (over all views); 0 where the views together see fewer than
        ``min_inside`` x R points."""
        hits = np.zeros(points.shape[0])
        inside = np.zeros(points.shape[0])
        for ego2ego, K, cam2ego, mask in self.views:
            moved = points @ ego2ego[:3, :3].T + ego2ego[:3, 3]
            uv, depth = project_points(torch.from_numpy(moved),
                                       torch.from_numpy(K),
                                       torch.from_numpy(cam2ego))
            uv, depth = np.round(uv.numpy()).astype(np.int64), depth.numpy()
            h, w = mask.shape
            ok = (valid & (depth > 0.1) & (uv[..., 0] >= 0) & (uv[..., 0] < w)
                  & (uv[..., 1] >= 0) & (uv[..., 1] < h))
            hit = np.zeros(ok.shape, dtype=bool)
            hit[ok] = mask[uv[..., 1][ok], uv[..., 0][ok]] == instance
            hits += hit.sum(axis=1)
            inside += ok.sum(axis=1)
        enough = inside >= min_inside * points.shape[1]
        return np.where(enough, hits / np.maximum(inside, 1), 0.0)


@LABEL_GENERATORS.register_module()
class IPMLabeler:
    """Weak labels by IPM: on the ground plane, or on per-instance raised
    ground models (see the module's description).

    Args:
        mode (str): 'flat' or 'elevation'.
        surface (str): in 'elevation' mode, what an instance's elevation
            raises: 'trajectory' (the drive's ground from the poses) or
            'plane' (the ground plane: one horizontal plane per instance).
        ground_height (float): the ground's z in the ego frame, metres (0
            where the ego origin is on the ground, as in the synthetic
            world; about -0.33 for Argoverse 2's rear-axle origin).
        search_range (float): elevations searched within +-search_range,
            metres (0: no search, the ground model as it is).
        coarse_step (float): coarse candidate spacing, metres.
        fine_step (float): fine candidate spacing around the coarse best,
            metres.
        prior_weight (float): consistency (a fraction) given up per metre
            of |elevation|; among equally good elevations the middle one
            wins.
        max_rays (int): pixels per instance used in the search (a fixed,
            evenly spaced subset).
        max_distance (float): points farther than this along their ray are
            dropped, metres.
        dilate (int): the neighbouring frames' instance masks are grown by
            this many pixels for scoring.
        accumulate (bool): also fit a frame's polylines with the instance's
            points from the neighbouring frames, carried through the poses.
        pc_range (Sequence[float]): perception range (x_min, y_min, z_min,
            x_max, y_max, z_max), ego frame, metres.
        num_points (int): points per element, P.
    """

    #: the label sets' name in their provenance (``meta.label_set``)
    label_set = 'ipm'

    def __init__(self,
                 mode: str = 'elevation',
                 surface: str = 'trajectory',
                 ground_height: float = 0.0,
                 search_range: float = 1.0,
                 coarse_step: float = 0.25,
                 fine_step: float = 0.05,
                 prior_weight: float = 1.0,
                 max_rays: int = 256,
                 max_distance: float = 60.0,
                 dilate: int = 1,
                 accumulate: bool = False,
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 num_points: int = 20):
        if mode not in ('flat', 'elevation'):
            raise ValueError(f"mode must be 'flat' or 'elevation', got "
                             f'{mode!r}')
        if surface not in ('trajectory', 'plane'):
            raise ValueError(f"surface must be 'trajectory' or 'plane', got "
                             f'{surface!r}')
        for name, value in (('search_range', search_range),
                            ('prior_weight', prior_weight)):
            if value < 0:
                raise ValueError(f'{name} must be >= 0, got {value}')
        for name, value in (('coarse_step', coarse_step),
                            ('fine_step', fine_step),
                            ('max_distance', max_distance),
                            ('max_rays', max_rays)):
            if value <= 0:
                raise ValueError(f'{name} must be > 0, got {value}')
        if dilate < 0 or num_points < 2:
            raise ValueError(f'dilate must be >= 0 and num_points >= 2, got '
                             f'{dilate} and {num_points}')
        self.mode = mode
        self.surface = surface
        self.ground_height = ground_height
        self.search_range = search_range
        self.coarse_step = coarse_step
        self.fine_step = fine_step
        self.prior_weight = prior_weight
        self.max_rays = max_rays
        self.max_distance = max_distance
        self.dilate = dilate
        self.accumulate = accumulate
        self.pc_range = tuple(float(v) for v in pc_range)
        self.num_points = num_points

    @property
    def uses_surface(self) -> bool:
        """Whether the ground model is the drive's surface from the poses."""
        return self.mode == 'elevation' and self.surface == 'trajectory'

    def settings(self) -> dict:
        """The labeler's settings (for provenance)."""
        return dict(
            generator='IPMLabeler', mode=self.mode, surface=self.surface,
            ground_height=self.ground_height,
            search_range=self.search_range, coarse_step=self.coarse_step,
            fine_step=self.fine_step, prior_weight=self.prior_weight,
            max_rays=self.max_rays, max_distance=self.max_distance,
            dilate=self.dilate, accumulate=self.accumulate,
            pc_range=list(self.pc_range), num_points=self.num_points)

    def scene_surface(self, ego2global: np.ndarray) -> HeightField:
        """The ground along a drive, from its poses (world frame).

        Args:
            ego2global (ndarray): (T, 4, 4) the scene's ego poses.
        """
        return trajectory_surface(ego2global, self.ground_height)

    def _candidates(self):
        """Coarse elevations and fine offsets: symmetric grids through 0."""
        steps = int(np.floor(self.search_range / self.coarse_step + 1e-9))
        coarse = np.arange(-steps, steps + 1) * self.coarse_step
        steps = int(np.floor(self.coarse_step / self.fine_step + 1e-9))
        fine = np.arange(-steps, steps + 1) * self.fine_step
        return coarse, fine

    def elevations(self, sample: dict, neighbours: Sequence[dict],
                   ground: GroundModel, origins: np.ndarray,
                   directions: np.ndarray,
                   instances: np.ndarray) -> np.ndarray:
        """The elevation of every labelled pixel's instance.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            ground (GroundModel): the frame's ground model.
            origins (ndarray): (M, 3) ray origins of the labelled pixels,
                ego frame.
            directions (ndarray): (M, 3) their unit directions.
            instances (ndarray): (M,) their instance ids.

        Returns:
            ndarray: (M,) elevation of each pixel's instance above the
            ground model, metres (0 in 'flat' mode, without a search, or
            where the neighbours never see the instance).
        """
        out = np.zeros(len(instances))
        if self.mode == 'flat' or self.search_range == 0 or not neighbours:
            return out
        views = _Views(sample, neighbours, self.dilate)
        coarse, fine = self._candidates()
        for inst in np.unique(instances):
            members = np.flatnonzero(instances == inst)
            index = members
            if len(index) > self.max_rays:
                index = index[np.linspace(0, len(index) - 1,
                                          self.max_rays).astype(int)]
            best = 0.0
            for candidates in (coarse, None):
                if candidates is None:
                    candidates = best + fine
                    candidates = candidates[np.abs(candidates) <=
                                            self.search_range + 1e-9]
                points, valid = ground.cast(origins[index], directions[index],
                                            candidates)
                score = views.consistency(points, valid, inst)
                if score.max() <= 0:
                    break
                score = score - self.prior_weight * np.abs(candidates)
                best = float(np.median(
                    candidates[score >= score.max() - 1e-9]))
            out[members] = best
        return out

    def frame_points(self, sample: dict, neighbours: Sequence[dict],
                     surface: Optional[HeightField] = None):
        """IPM points of a frame's labelled pixels, ego frame.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            surface (HeightField, optional): the drive's ground, world frame
                (:meth:`scene_surface`; needed by the 'trajectory' surface).

        Returns:
            tuple: ``points`` (M, 3), ``classes`` (M,) and ``instances``
            (M,) of the pixels whose rays meet their ground within
            ``max_distance``.
        """
        if self.uses_surface and surface is None:
            raise ValueError(f'{sample["token"]}: the trajectory surface '
                             "needs the scene's poses (scene_surface)")
        ground = GroundModel(sample['ego2global'], self.ground_height,
                             surface if self.uses_surface else None,
                             self.max_distance)
        origins, directions, classes, instances = labelled_rays(sample)
        lift = self.elevations(sample, neighbours, ground, origins,
                               directions, instances)
        points = np.zeros((len(lift), 3))
        hit = np.zeros(len(lift), dtype=bool)
        for value in np.unique(lift):  # one cast per distinct elevation
            rows = np.flatnonzero(lift == value)
            p, h = ground.cast(origins[rows], directions[rows], [value])
            points[rows], hit[rows] = p[0], h[0]
        return points[hit], classes[hit], instances[hit]

    def fit(self, groups: Sequence[tuple]) -> MapElements:
        """Map elements from groups of labelled points.

        Args:
            groups (Sequence[tuple]): (points (M, 3) in the frame's ego
                frame, classes (M,), instances (M,)) from the frame and,
                when accumulating, its neighbours.

        Returns:
            MapElements: (N, P, 3) ego frame, no scores.
        """
        points, classes, instances = (np.concatenate(x)
                                      for x in zip(*groups))
        if not len(points):
            return MapElements.empty(self.num_points, 3)
        return fit_instances(points, instances, classes, self.pc_range,
                             self.num_points)

    def label_frame(self, sample: dict, neighbours: Sequence[dict],
                    surface: Optional[HeightField] = None) -> MapElements:
        """Weak labels of one frame (its own pixels only).

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            surface (HeightField, optional): the drive's ground, world
                frame (see :meth:`frame_points`).

        Returns:
            MapElements: (N, P, 3) ego frame, no scores.
        """
        return self.fit([self.frame_points(sample, neighbours, surface)])

    def label_scenes(self, dataset, skip: Iterable[str] = (),
                     progress: bool = True
                     ) -> Iterator[Tuple[str, Dict[str, MapElements]]]:
        """Weak labels scene by scene (only one scene's points are held at a
        time), for callers that keep finished scenes (resuming).

        Args:
            dataset (BaseMapDataset): frames with 2D labels (images need not
                be loaded). Neighbours outside the dataset are skipped.
            skip (Iterable[str]): scenes not to label.
            progress (bool): show a progress bar.

        Yields:
            tuple: the scene and its frames' labels (token -> MapElements).
        """
        skip = set(skip)
        scenes = {}
        for index, info in enumerate(dataset.data_list):
            if info['scene'] not in skip:
                scenes.setdefault(info['scene'], []).append(index)
        known = {info['token'] for info in dataset.data_list}
        with tqdm(total=sum(map(len, scenes.values())),
                  desc=f'IPM ({self.mode})', unit='frame',
                  disable=not progress) as bar:
            for scene, indices in scenes.items():
                indices.sort(
                    key=lambda i: dataset.data_list[i]['frame_index'])
                surface = (self.scene_surface(np.array(
                    [dataset.data_list[i]['ego2global'] for i in indices],
                    np.float64)) if self.uses_surface else None)
                yield scene, self._label_scene(dataset, indices, known,
                                               surface, bar)

    def label_dataset(self, dataset, progress: bool = True
                      ) -> Dict[str, MapElements]:
        """Weak labels of every frame of a dataset (see
        :meth:`label_scenes`).

        Returns:
            dict: token -> MapElements, in dataset order.
        """
        out = {}
        for _, labels in self.label_scenes(dataset, progress=progress):
            out.update(labels)
        return {info['token']: out[info['token']]
                for info in dataset.data_list}

    def _label_scene(self, dataset, indices, known, surface, bar):
        cache = {}

        def frame(token):
            if token not in cache:
                if len(cache) > 64:
                    cache.pop(next(iter(cache)))
                cache[token] = dataset[dataset.index_of(token)]
            return cache[token]

        def neighbours_of(info):
            return [t for t in info['neighbours'].values()
                    if t is not None and t in known]

        points, out = {}, {}  # points: token -> world points, classes, ids
        for i in indices:
            info = dataset.data_list[i]
            token = info['token']
            try:
                sample = frame(token)
                others = ([frame(t) for t in neighbours_of(info)]
                          if self.mode == 'elevation' else [])
                p, c, k = self.frame_points(sample, others, surface)
            except (ValueError, IndexError, KeyError) as e:
                raise ValueError(f'{token}: {e}') from e
            if not self.accumulate:
                out[token] = self.fit([(p, c, k)])
            else:
                pose = sample['ego2global']
                points[token] = (p @ pose[:3, :3].T + pose[:3, 3], c, k)
            bar.update()
        for i in indices if self.accumulate else ():
            info = dataset.data_list[i]
            world2ego = np.linalg.inv(np.asarray(info['ego2global']))
            tokens = [info['token']] + neighbours_of(info)
            out[info['token']] = self.fit([
                (points[t][0] @ world2ego[:3, :3].T + world2ego[:3, 3],
                 points[t][1], points[t][2]) for t in tokens
            ])
        return out
