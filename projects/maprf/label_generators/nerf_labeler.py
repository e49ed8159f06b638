"""NeRFLabeler: pseudo labels from a trained MC-NeRF (paper, Sec. III-B,
"Pseudo-Label Generation").

For every labelled pixel of a frame (or an evenly spaced subset,
``max_rays``) the ray is rendered with the frame's neural points (its kept
predictions) and the sample of largest density becomes a 3D point:

- ``select='instance'`` (the default): of the samples whose nearest neural
  point comes from a prediction matched to the pixel's 2D instance (Map-
  to-Ray Matching's ``instances``); a pixel whose instance has no matched
  prediction (or a matcher that matches no 2D instances) takes every
  sample, as ``'density'`` does. A ray that passes near another element
  (a divider's ray over a boundary) then keeps to its own element;
- ``'density'``: of all the ray's samples (the paper's choice);
- ``'weight'``: the largest compositing weight instead.

Points are grouped by the pixels' instance ids and fitted into map
elements with the polyline fitting of the IPM labels
(:func:`fit_instances`: thinning, ordered curves or a crossing polygon,
clipping to the perception range, resampling).

A ray whose largest density is below ``min_density`` (no neural point
near it, or the field puts nothing there) gives no point. An instance none
of whose rays gives a point in a frame is counted (:attr:`stats`) and
handled as ``fallback`` says:

- ``'drop'``: no label for it in that frame;
- ``'prediction'``: the kept prediction the matcher matched to that 2D
  instance (Map-to-Ray Matching's ``instances``), if any, as it is;
- ``'ipm'``: its IPM points (the :class:`IPMLabeler` given as ``ipm``),
  fitted with the rest.

Inputs are the 2D labels, calibration, poses, the map model's predictions
and the matches: nothing here reads a 3D map.
"""
from typing import Dict, Optional, Sequence

import numpy as np
import torch

from ..datasets.scene_frames import SceneFrames
from ..registry import LABEL_GENERATORS
from ..structures import (NO_INSTANCE, InstanceMatches, LabelledRays,
                          MapElements, MapPrediction)
from .base_label_generator import BaseLabelGenerator
from .ipm_labeler import IPMLabeler
from .polyline_fitting import fit_instances

__all__ = ['NeRFLabeler']

_FALLBACKS = ('drop', 'prediction', 'ipm')
_SELECTS = ('instance', 'density', 'weight')


@LABEL_GENERATORS.register_module()
class NeRFLabeler(BaseLabelGenerator):
    """Pseudo labels from the MC-NeRF (see the module's description).

    Args:
        nerf: the trained field (:class:`MCNeRF`: ``neural_points`` and
            ``render_chunked``).
        predictions (dict): token -> the frame's MapPrediction (with
            instance features).
        matches (dict): token -> the frame's InstanceMatches.
        max_rays (int, optional): labelled rays rendered per frame, evenly
            spaced over its pixels (None: all).
        select (str): 'instance', 'density' or 'weight'.
        min_density (float): rays whose largest density is below this give
            no point, 1/m.
        fallback (str): 'drop', 'prediction' or 'ipm'.
        ipm (dict, optional): :class:`IPMLabeler` arguments for the 'ipm'
            fallback.
        pc_range (Sequence[float]): perception range (x_min, y_min, z_min,
            x_max, y_max, z_max), ego frame, metres.
        num_points (int): points per element, P.
        provenance (dict, optional): JSON-ready provenance of the field
            and the matches (e.g. their settings), recorded in
            :meth:`settings`.
    """

    label_set = 'nerf'
    needs_nerf = True

    def __init__(self,
                 nerf=None,
                 predictions: Optional[Dict[str, MapPrediction]] = None,
                 matches: Optional[Dict[str, InstanceMatches]] = None,
                 max_rays: Optional[int] = None,
                 select: str = 'instance',
                 min_density: float = 0.1,
                 fallback: str = 'drop',
                 ipm: Optional[dict] = None,
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 num_points: int = 20,
                 provenance: Optional[dict] = None):
        if select not in _SELECTS:
            raise ValueError(f'select must be one of {_SELECTS}, got '
                             f'{select!r}')
        if fallback not in _FALLBACKS:
            raise ValueError(f'fallback must be one of {_FALLBACKS}, got '
                             f'{fallback!r}')
        if max_rays is not None and max_rays < 1:
            raise ValueError(f'max_rays must be >= 1 or None, got {max_rays}')
        self.nerf = nerf
        self.predictions = predictions or {}
        self.matches = matches or {}
        self.max_rays = max_rays
        self.select = select
        self.min_density = min_density
        self.fallback = fallback
        self.ipm_cfg = dict(ipm or {})
        self.ipm = IPMLabeler(**self.ipm_cfg) if fallback == 'ipm' else None
        self.pc_range = tuple(float(v) for v in pc_range)
        self.num_points = num_points
        self.provenance = dict(provenance or {})
        #: counts over the frames labelled so far: ``instances`` seen,
        #: ``empty`` (no density on any ray), ``fallback`` (of those, how
        #: many the fallback labelled)
        self.stats = dict(frames=0, rays=0, instances=0, empty=0,
                          fallback=0)

    def description(self) -> str:
        return 'NeRF pseudo labels'

    def settings(self) -> dict:
        """The labeler's settings and its field's provenance."""
        return dict(generator='NeRFLabeler', max_rays=self.max_rays,
                    select=self.select, min_density=self.min_density,
                    fallback=self.fallback, ipm=self.ipm_cfg,
                    pc_range=list(self.pc_range),
                    num_points=self.num_points, **self.provenance)

    def frame_rays(self, sample: dict) -> LabelledRays:
        """The labelled rays rendered for a frame (all, or ``max_rays``
        evenly spaced)."""
        rays = LabelledRays.from_sample(sample)
        if self.max_rays is None or len(rays) <= self.max_rays:
            return rays
        return rays.select(np.unique(np.linspace(
            0, len(rays) - 1, self.max_rays).round().astype(np.int64)))

    def frame_points(self, sample: dict, conditions: MapPrediction,
                     matches: Optional[InstanceMatches] = None):
        """The max-density points of a frame's labelled rays.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            conditions (MapPrediction): its kept predictions.
            matches (InstanceMatches, optional): their matches (the 2D
                instance of each kept prediction, for ``'instance'``;
                None: no instances, every sample counts).

        Returns:
            tuple: ``points`` (M', 3) ego frame, metres, ``classes`` (M',)
            and ``instances`` (M',) of the rays that give a point, and the
            frame's ``rays`` (LabelledRays).
        """
        rays = self.frame_rays(sample)
        nerf = self.nerf
        device = nerf.device
        args = (torch.as_tensor(rays.origins, dtype=torch.float32,
                                device=device),
                torch.as_tensor(rays.directions, dtype=torch.float32,
                                device=device),
                torch.zeros(len(rays), dtype=torch.long, device=device),
                nerf.neural_points([conditions]))
        if self.select == 'instance':
            owners = (matches.instances if matches is not None else
                      np.full(len(conditions.elements), NO_INSTANCE))
            matched = owners[owners != NO_INSTANCE]
            groups = np.where(np.isin(rays.instances, matched),
                              rays.instances, -1)
            best, depth = nerf.densest_in_groups(
                *args, torch.as_tensor(groups, device=device),
                torch.as_tensor(owners, device=device)[args[3].elements])
        else:
            renderings = nerf.render_chunked(*args)
            best = renderings.max_density
            depth = (renderings.max_density_depth if self.select == 'density'
                     else renderings.max_weight_depth)
        depth = depth.numpy()
        ok = best.numpy() >= self.min_density
        points = rays.origins + depth[:, None] * rays.directions
        return points[ok], rays.classes[ok], rays.instances[ok], rays

    def label_frame(self, sample: dict, conditions: MapPrediction,
                    matches: InstanceMatches,
                    scene: SceneFrames) -> MapElements:
        """Pseudo labels of one frame.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded).
            conditions (MapPrediction): its kept predictions
                (``matches.select`` of its prediction).
            matches (InstanceMatches): the frame's matches.
            scene (SceneFrames): its scene (neighbours and poses for the
                'ipm' fallback).

        Returns:
            MapElements: (N, P, 3) ego frame, no scores, the instance id
            each element labels.
        """
        points, classes, instances, rays = self.frame_points(
            sample, conditions, matches)
        seen = np.unique(rays.instances)
        empty = np.setdiff1d(seen, instances)
        self.stats['frames'] += 1
        self.stats['rays'] += len(rays)
        self.stats['instances'] += len(seen)
        self.stats['empty'] += len(empty)
        extra = []
        if len(empty) and self.fallback == 'ipm':
            p, c, k = self._ipm_points(sample, scene)
            keep = np.isin(k, empty)
            self.stats['fallback'] += len(np.unique(k[keep]))
            points, classes, instances = (
                np.concatenate([points, p[keep]]),
                np.concatenate([classes, c[keep]]),
                np.concatenate([instances, k[keep]]))
        if len(empty) and self.fallback == 'prediction':
            rows = np.flatnonzero(np.isin(matches.instances, empty))
            self.stats['fallback'] += len(rows)
            extra = conditions.elements[rows]
            extra = [MapElements(extra.labels, extra.points,
                                 instances=matches.instances[rows])]
        labels = (fit_instances(points, instances, classes, self.pc_range,
                                self.num_points) if len(points) else
                  MapElements.empty(self.num_points, 3, with_instances=True))
        return MapElements.concatenate([labels, *extra], self.num_points)

    def _ipm_points(self, sample, scene):
        ground = -float(scene.data_meta.get('ego_height', 0.0))
        surface = (self.ipm.scene_surface(scene.poses, ground)
                   if self.ipm.uses_surface else None)
        info = scene.infos[scene.tokens.index(sample['token'])]
        neighbours = [scene.sample(t)
                      for t in self.ipm.neighbour_tokens(scene, info)]
        return self.ipm.frame_points(sample, neighbours, surface, ground)

    def label_scene(self, scene: SceneFrames) -> Dict[str, MapElements]:
        """Pseudo labels of every frame of a scene (each frame needs its
        predictions and matches; one that keeps none has no neural points,
        so all its instances go to the fallback)."""
        out = {}
        for token in scene.tokens:
            if token not in self.predictions or token not in self.matches:
                raise ValueError(f'{token}: no predictions or matches for '
                                 'this frame')
            matches = self.matches[token]
            conditions = matches.select(self.predictions[token])
            try:
                out[token] = self.label_frame(scene.sample(token),
                                              conditions, matches, scene)
            except (ValueError, IndexError, KeyError) as e:
                raise ValueError(f'{token}: {e}') from e
        return out
