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

Before the instances' elevations, the frame's ground is tilted across the
drive (``z += s y``, ``y`` lateral in the ego frame) by the cross slope
``s`` that is most consistent over its instances, one slope on each side
of the ego by default: the poses give the roll of the lane the car is on,
but a road can slope away from it (on the Argoverse 2 log adcf7d18 the
ground under the far boundaries sits 0.4 m off the drive's ground), and a
crowned road falls away on both sides.

h_k is the elevation at which the instance's points, carried through the
poses into the neighbouring frames (default -2 s and +2 s; where the ego
stood still, the first frames beyond them at least ``min_baseline`` away,
since frames taken from one place cannot tell heights apart) and projected
into their cameras, land best on that instance's labelled pixels there
(cross-frame reprojection consistency; instance ids are the same in every
frame), less ``prior_weight`` per metre of |h_k|: consistency cannot tell
heights apart for a line parallel to the drive, which projects onto the
same image line from every height, so weak evidence leaves the ground
model as it is (:mod:`.elevation_search`). Points are then grouped by
instance and fitted into polylines (:mod:`.polyline_fitting`).

Inputs are 2D labels, calibration and poses only: nothing here reads a 3D
map.
"""
from typing import Optional, Sequence

import numpy as np

from ..datasets.scene_frames import MIN_BASELINE, SceneFrames
from ..geometry import HeightField
from ..registry import LABEL_GENERATORS
from ..structures import LabelledRays, MapElements
from .base_label_generator import BaseLabelGenerator
from .elevation_search import (ReprojectionConsistency, search_cross_slope,
                               search_elevations, slope_lifts)
from .ground_model import GroundModel
from .polyline_fitting import fit_instances
from .trajectory_surface import trajectory_surface

__all__ = ['IPMLabeler']


@LABEL_GENERATORS.register_module()
class IPMLabeler(BaseLabelGenerator):
    """Weak labels by IPM: on the ground plane, or on per-instance raised
    ground models (see the module's description).

    Args:
        mode (str): 'flat' or 'elevation'.
        surface (str): in 'elevation' mode, what an instance's elevation
            raises: 'trajectory' (the drive's ground from the poses) or
            'plane' (the ground plane: one horizontal plane per instance).
        ground_height (float, optional): the ground's z in the ego frame,
            metres. None (the default): minus the data root's
            ``ego_height`` (the ego origin's height above the ground, which
            the converters record in ``meta.json``: 0 for the synthetic
            world, about 0.33 for Argoverse 2's rear-axle origin; 0 where
            the data root records none).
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
        cross_slope_range (float): in 'elevation' mode, before the
            instances' elevations, the frame's ground is tilted across the
            drive by the slope (rise per metre to the left) within
            +-cross_slope_range that is most consistent over all its
            instances (0: no tilt).
        cross_slope_step (float): slope candidate spacing.
        cross_slope_prior (float): mean consistency given up per unit of
            |slope|.
        cross_slope_sides (int): 2 (the default), one slope on each side
            of the ego, each found from the instances' rays on its side (a
            crowned road falls away on both sides), or 1, one slope across
            the whole road.
        max_distance (float): points farther than this along their ray are
            dropped, metres.
        dilate (int): the neighbouring frames' instance masks are grown by
            this many pixels for scoring.
        min_baseline (float): a neighbouring frame less than this far from
            the frame (the ego stood still) is replaced by the first frame
            beyond it that is this far (:meth:`SceneFrames.neighbours`),
            metres; 0: the info's neighbours as they are.
        accumulate (bool): also fit a frame's polylines with the instance's
            points from the neighbouring frames, carried through the poses.
        pc_range (Sequence[float]): perception range (x_min, y_min, z_min,
            x_max, y_max, z_max), ego frame, metres.
        num_points (int): points per element, P.
    """

    label_set = 'ipm'

    def __init__(self,
                 mode: str = 'elevation',
                 surface: str = 'trajectory',
                 ground_height: Optional[float] = None,
                 search_range: float = 1.0,
                 coarse_step: float = 0.25,
                 fine_step: float = 0.05,
                 prior_weight: float = 1.0,
                 max_rays: int = 256,
                 cross_slope_range: float = 0.05,
                 cross_slope_step: float = 0.01,
                 cross_slope_prior: float = 0.5,
                 cross_slope_sides: int = 2,
                 max_distance: float = 60.0,
                 dilate: int = 1,
                 min_baseline: float = MIN_BASELINE,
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
                            ('prior_weight', prior_weight),
                            ('cross_slope_range', cross_slope_range),
                            ('cross_slope_prior', cross_slope_prior),
                            ('min_baseline', min_baseline)):
            if value < 0:
                raise ValueError(f'{name} must be >= 0, got {value}')
        for name, value in (('coarse_step', coarse_step),
                            ('fine_step', fine_step),
                            ('max_distance', max_distance),
                            ('max_rays', max_rays),
                            ('cross_slope_step', cross_slope_step)):
            if value <= 0:
                raise ValueError(f'{name} must be > 0, got {value}')
        if cross_slope_sides not in (1, 2):
            raise ValueError(f'cross_slope_sides must be 1 or 2, got '
                             f'{cross_slope_sides}')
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
        self.cross_slope_range = cross_slope_range
        self.cross_slope_step = cross_slope_step
        self.cross_slope_prior = cross_slope_prior
        self.cross_slope_sides = cross_slope_sides
        self.max_distance = max_distance
        self.dilate = dilate
        self.min_baseline = float(min_baseline)
        self.accumulate = accumulate
        self.pc_range = tuple(float(v) for v in pc_range)
        self.num_points = num_points

    @property
    def uses_surface(self) -> bool:
        """Whether the ground model is the drive's surface from the poses."""
        return self.mode == 'elevation' and self.surface == 'trajectory'

    def description(self) -> str:
        return f'IPM ({self.mode})'

    def settings(self) -> dict:
        """The labeler's settings (for provenance)."""
        return dict(
            generator='IPMLabeler', mode=self.mode, surface=self.surface,
            ground_height=self.ground_height,
            search_range=self.search_range, coarse_step=self.coarse_step,
            fine_step=self.fine_step, prior_weight=self.prior_weight,
            max_rays=self.max_rays,
            cross_slope_range=self.cross_slope_range,
            cross_slope_step=self.cross_slope_step,
            cross_slope_prior=self.cross_slope_prior,
            cross_slope_sides=self.cross_slope_sides,
            max_distance=self.max_distance,
            dilate=self.dilate, min_baseline=self.min_baseline,
            accumulate=self.accumulate,
            pc_range=list(self.pc_range), num_points=self.num_points)

    def scene_surface(self, ego2global: np.ndarray,
                      ground_height: Optional[float] = None) -> HeightField:
        """The ground along a drive, from its poses (world frame).

        Args:
            ego2global (ndarray): (T, 4, 4) the scene's ego poses.
            ground_height (float, optional): see :meth:`frame_points`.
        """
        return trajectory_surface(ego2global,
                                  self._ground_height(ground_height))

    def _candidates(self):
        """Coarse elevations and fine offsets: symmetric grids through 0."""
        steps = int(np.floor(self.search_range / self.coarse_step + 1e-9))
        coarse = np.arange(-steps, steps + 1) * self.coarse_step
        steps = int(np.floor(self.coarse_step / self.fine_step + 1e-9))
        fine = np.arange(-steps, steps + 1) * self.fine_step
        return coarse, fine

    def neighbour_tokens(self, scene: SceneFrames, info: dict) -> list:
        """The frames whose labels score a frame's elevations (none in
        'flat' mode): its neighbours, at least ``min_baseline`` away where
        the scene has such frames.

        Args:
            scene (SceneFrames): the frame's scene.
            info (dict): the frame's info.
        """
        if self.mode == 'flat':
            return []
        return scene.neighbours(info, self.min_baseline)

    def elevations(self, sample: dict, neighbours: Sequence[dict],
                   ground: GroundModel, rays: LabelledRays) -> np.ndarray:
        """How far the ground model is raised under every labelled pixel:
        the frame's cross slope, if searched, plus the pixel's instance's
        elevation.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            ground (GroundModel): the frame's ground model.
            rays (LabelledRays): the frame's labelled rays.

        Returns:
            ndarray: (M,) rise under each ray, metres (0 in 'flat' mode or
            without neighbours; no elevation where the neighbours never
            see the instance).
        """
        if self.mode == 'flat' or not neighbours:
            return np.zeros(len(rays))
        views = ReprojectionConsistency(sample, neighbours, self.dilate)
        base = np.zeros(len(rays))
        if self.cross_slope_range > 0:
            steps = int(np.floor(self.cross_slope_range /
                                 self.cross_slope_step + 1e-9))
            slope = search_cross_slope(
                ground, rays.origins, rays.directions, rays.instances, views,
                np.arange(-steps, steps + 1) * self.cross_slope_step,
                self.cross_slope_prior, self.max_rays,
                self.cross_slope_sides)
            base = slope_lifts(ground, rays.origins, rays.directions,
                               slope[None])[0]
        if self.search_range == 0:
            return base
        coarse, fine = self._candidates()
        return base + search_elevations(
            ground, rays.origins, rays.directions, rays.instances, views,
            coarse, fine, self.search_range, self.prior_weight,
            self.max_rays, base)

    def cast_rays(self, sample: dict, neighbours: Sequence[dict],
                  surface: Optional[HeightField] = None,
                  ground_height: Optional[float] = None):
        """Every labelled pixel's ray of a frame cast onto its ground model.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            surface (HeightField, optional): the drive's ground, world frame
                (:meth:`scene_surface`; needed by the 'trajectory' surface).
            ground_height (float, optional): the ground's z in the ego
                frame, metres, where the labeler's own ``ground_height`` is
                None (default 0).

        Returns:
            tuple: ``rays`` (LabelledRays, M rays), ``points`` (M, 3) ego
            frame, metres, and ``hit`` (M,) bool: the ray meets its ground
            within ``max_distance``.
        """
        if self.uses_surface and surface is None:
            raise ValueError(f'{sample["token"]}: the trajectory surface '
                             "needs the scene's poses (scene_surface)")
        ground = GroundModel(sample['ego2global'],
                             self._ground_height(ground_height),
                             surface if self.uses_surface else None,
                             self.max_distance)
        rays = LabelledRays.from_sample(sample)
        lift = self.elevations(sample, neighbours, ground, rays)
        points, hit = ground.cast(rays.origins, rays.directions, lift[None])
        return rays, points[0], hit[0]

    def frame_points(self, sample: dict, neighbours: Sequence[dict],
                     surface: Optional[HeightField] = None,
                     ground_height: Optional[float] = None):
        """IPM points of a frame's labelled pixels, ego frame (arguments as
        :meth:`cast_rays`).

        Returns:
            tuple: ``points`` (M, 3), ``classes`` (M,) and ``instances``
            (M,) of the pixels whose rays meet their ground within
            ``max_distance``.
        """
        rays, points, hit = self.cast_rays(sample, neighbours, surface,
                                           ground_height)
        return points[hit], rays.classes[hit], rays.instances[hit]

    def scene_ground_height(self, data_meta: dict) -> float:
        """The ground's z in the ego frame for a data root: the labeler's
        ``ground_height``, or minus the root's recorded ``ego_height``.

        Args:
            data_meta (dict): the data root's ``meta.json``.
        """
        return self._ground_height(-float(data_meta.get('ego_height', 0.0)))

    def _ground_height(self, fallback: Optional[float]) -> float:
        if self.ground_height is not None:
            return self.ground_height
        return 0.0 if fallback is None else float(fallback)

    def fit(self, groups: Sequence[tuple]) -> MapElements:
        """Map elements from groups of labelled points.

        Args:
            groups (Sequence[tuple]): (points (M, 3) in the frame's ego
                frame, classes (M,), instances (M,)) from the frame and,
                when accumulating, its neighbours.

        Returns:
            MapElements: (N, P, 3) ego frame, no scores, the instance id
            each element was fitted from.
        """
        points, classes, instances = (np.concatenate(x)
                                      for x in zip(*groups))
        if not len(points):
            return MapElements.empty(self.num_points, 3, with_instances=True)
        return fit_instances(points, instances, classes, self.pc_range,
                             self.num_points)

    def label_frame(self, sample: dict, neighbours: Sequence[dict],
                    surface: Optional[HeightField] = None,
                    ground_height: Optional[float] = None) -> MapElements:
        """Weak labels of one frame (its own pixels only).

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            neighbours (Sequence[dict]): neighbouring frames, likewise.
            surface (HeightField, optional): the drive's ground, world
                frame (see :meth:`frame_points`).
            ground_height (float, optional): see :meth:`frame_points`.

        Returns:
            MapElements: (N, P, 3) ego frame, no scores.
        """
        return self.fit([self.frame_points(sample, neighbours, surface,
                                           ground_height)])

    def label_scene(self, scene: SceneFrames) -> dict:
        """Weak labels of every frame of a scene (see
        :class:`BaseLabelGenerator`); the ground's height comes from the
        data root's ``ego_height`` where ``ground_height`` is None."""
        ground_height = self.scene_ground_height(scene.data_meta)
        surface = (self.scene_surface(scene.poses, ground_height)
                   if self.uses_surface else None)
        points, out = {}, {}  # points: token -> world points, classes, ids
        for info in scene.infos:
            token = info['token']
            try:
                sample = scene.sample(token)
                others = [scene.sample(t)
                          for t in self.neighbour_tokens(scene, info)]
                p, c, k = self.frame_points(sample, others, surface,
                                            ground_height)
            except (ValueError, IndexError, KeyError) as e:
                raise ValueError(f'{token}: {e}') from e
            if not self.accumulate:
                out[token] = self.fit([(p, c, k)])
            else:
                pose = np.asarray(sample['ego2global'], np.float64)
                points[token] = (p @ pose[:3, :3].T + pose[:3, 3], c, k)
        for info in scene.infos if self.accumulate else ():
            world2ego = np.linalg.inv(np.asarray(info['ego2global']))
            tokens = [info['token']] + scene.neighbours(info)
            out[info['token']] = self.fit([
                (points[t][0] @ world2ego[:3, :3].T + world2ego[:3, 3],
                 points[t][1], points[t][2]) for t in tokens
            ])
        return out
