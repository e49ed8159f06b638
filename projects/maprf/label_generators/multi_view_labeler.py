"""MultiViewLabeler: pseudo labels by moving each kept prediction to where
its 2D instance's labels in the frame and its auxiliary frames agree (a
CPU variant of the MC-NeRF round's job; docs/self_training.md,
"Multi-view fitting").

For every kept prediction matched to a 2D instance (Map-to-Ray
Matching's ``instances``), a rigid offset is searched
(:func:`fit_offsets`) that minimises the element's support cost in the
views (the frame and its auxiliary frames, picked as the IPM labels pick
theirs: :meth:`SceneFrames.neighbours` with ``min_baseline``) plus
``anchor_weight`` times its mean robust distance from the instance's
elements in the previous round's label set (the elevation-IPM labels in
round 1: the ground's prior. The views fix a line up to a move within the
plane through the camera and the line, which for lines along the drive
the auxiliary views hardly tilt; the previous labels tell where in that
plane a marking lies). The pseudo label is the moved element, clipped to
the perception range, with its instance's class (the 2D labels' majority)
and its instance id, which the next round reads.

Only instances the previous label set labels in the frame are labelled
(``new_instances=False``): on the default world's real round 1, 95 % of
the moved predictions of other instances (seen only in the auxiliary
frames, or too sparsely for the IPM labels) were more than a metre from
any GT element of their class (docs/benchmarks.md, "Labels from the
previous round's set").

Nothing the previous round had is lost where the predictions are silent
or wrong:

- an element of the previous label set whose instance no kept
  prediction explains is kept (``fallback='previous'``; ``'drop'``:
  none), and with ``fill_gaps`` the previous pieces of an explained one
  that lie away from its moved elements are added (a boundary ring seen
  in pieces, only some of them predicted; off by default: from GT
  conditions it added duplicates);
- with ``max_cost``, a moved element whose support cost is still above
  it is not kept, and its instance falls back the same way;
- with ``compare_previous``, an instance whose previous elements label it
  better than its moved elements (a lower mean support cost plus share of
  its pixels in the frame left uncovered) keeps the previous ones: the
  round keeps the better-supported of the new label and the last round's,
  by the 2D labels alone (docs/benchmarks.md, "What the field adds").

The previous label set must record each element's instance id (the IPM
labeler's and this labeler's sets do). Inputs are the 2D labels,
calibration, poses, the map model's predictions and matches and the
previous label set: nothing here reads a 3D map.
"""
from typing import Dict, Optional, Sequence

import numpy as np
import torch

from ..datasets.scene_frames import MIN_BASELINE, SceneFrames
from ..registry import LABEL_GENERATORS
from ..structures import (NO_INSTANCE, InstanceMatches, MapElements,
                          MapPrediction, clip_polyline, resample_polylines)
from .base_label_generator import BaseLabelGenerator
from .multi_view_fit import (InstanceViews, fit_offsets, support_costs,
                             visible_points)

__all__ = ['MultiViewLabeler']

_FALLBACKS = ('drop', 'previous')
_SEARCH = dict(xy_range=2.4, xy_step=0.6, z_range=1.2, z_step=0.4, levels=3,
               prior_weight=0.005)


@LABEL_GENERATORS.register_module()
class MultiViewLabeler(BaseLabelGenerator):
    """Pseudo labels from kept predictions moved onto their multi-view
    support (see the module's description).

    Args:
        predictions (dict): token -> the frame's MapPrediction.
        matches (dict): token -> the frame's InstanceMatches (a matcher
            that matches 2D instances; elements matched to none are not
            labels).
        previous (dict): token -> the frame's elements in the previous
            round's label set (MapElements with ``instances``).
        min_baseline (float): where the ego stood still, the auxiliary
            frames are the first at least this far away, metres (the
            IPM labels' default).
        aux_offsets (Sequence[float], optional): the views' auxiliary
            frames at these time offsets, seconds (None: the sample
            contract's neighbours; ``[]``: the frame alone).
        search (dict, optional): :func:`fit_offsets` grid and prior
            (``xy_range``, ``xy_step``, ``z_range``, ``z_step``, metres;
            ``levels``; ``prior_weight`` per square metre).
        sigma (float): the views' robust error scale, radians (0.0075: 2
            pixels of the default world's labels).
        min_visible (float): views seeing a smaller share of an element's
            points do not count.
        anchor_weight (float): weight of the distance from the instance's
            previous elements (0: the views alone).
        anchor_sigma (float): its robust scale, metres.
        max_cost (float, optional): moved elements costing more are
            replaced by their instance's fallback (None: all kept).
        new_instances (bool): also label the instances the previous set
            has no element of in the frame (their predictions moved).
        compare_previous (bool): an instance whose previous elements label
            it better than its moved elements (a lower mean support cost
            plus share of its own-view pixels left uncovered) keeps them.
        fill_gaps (float, optional): an explained instance's previous
            pieces whose median distance from its moved elements is above
            this are added (the parts no kept prediction covers), metres
            (None: none).
        fallback (str): 'previous' or 'drop'.
        pc_range (Sequence[float]): perception range (x_min, y_min, z_min,
            x_max, y_max, z_max), ego frame, metres.
        num_points (int): points per element, P.
        provenance (dict, optional): JSON-ready provenance of the
            predictions, matches and previous label set, recorded in
            :meth:`settings`.
    """

    label_set = 'multi_view'
    #: the round gives it the previous round's label set as ``previous``
    needs_previous = True

    def __init__(self,
                 predictions: Optional[Dict[str, MapPrediction]] = None,
                 matches: Optional[Dict[str, InstanceMatches]] = None,
                 previous: Optional[Dict[str, MapElements]] = None,
                 min_baseline: float = MIN_BASELINE,
                 aux_offsets: Optional[Sequence[float]] = None,
                 search: Optional[dict] = None,
                 sigma: float = 0.0075,
                 min_visible: float = 0.25,
                 anchor_weight: float = 1.0,
                 anchor_sigma: float = 0.5,
                 max_cost: Optional[float] = None,
                 new_instances: bool = False,
                 compare_previous: bool = True,
                 fill_gaps: Optional[float] = None,
                 fallback: str = 'previous',
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 num_points: int = 20,
                 provenance: Optional[dict] = None):
        if fallback not in _FALLBACKS:
            raise ValueError(f'fallback must be one of {_FALLBACKS}, got '
                             f'{fallback!r}')
        unknown = set(search or {}) - set(_SEARCH)
        if unknown:
            raise ValueError(f'unknown search settings {sorted(unknown)}; '
                             f'known: {sorted(_SEARCH)}')
        if sigma <= 0 or anchor_sigma <= 0 or anchor_weight < 0:
            raise ValueError(f'sigma and anchor_sigma must be > 0 and '
                             f'anchor_weight >= 0, got {sigma}, '
                             f'{anchor_sigma} and {anchor_weight}')
        self.predictions = predictions or {}
        self.matches = matches or {}
        self.previous = previous or {}
        self.min_baseline = float(min_baseline)
        self.aux_offsets = (None if aux_offsets is None else
                            [float(t) for t in aux_offsets])
        self.search = {**_SEARCH, **(search or {})}
        self.sigma = float(sigma)
        self.min_visible = float(min_visible)
        self.anchor_weight = float(anchor_weight)
        self.anchor_sigma = float(anchor_sigma)
        self.max_cost = max_cost
        self.new_instances = bool(new_instances)
        self.compare_previous = bool(compare_previous)
        self.fill_gaps = None if fill_gaps is None else float(fill_gaps)
        self.fallback = fallback
        self.pc_range = tuple(float(v) for v in pc_range)
        self.num_points = num_points
        self.provenance = dict(provenance or {})
        #: counts over the frames labelled so far: kept predictions
        #: ``moved`` (and ``replaced`` by their fallback, over
        #: ``max_cost``; ``unlabelled``: of instances the previous set
        #: has no element of, left out), instances whose previous elements were
        #: ``previous_better``, previous pieces added in ``gaps``, frame
        #: ``instances`` and those labelled by the ``fallback``;
        #: ``cost_before`` and ``cost_after``: the moved elements' summed
        #: support costs
        self.stats = dict(frames=0, moved=0, replaced=0, unlabelled=0,
                          previous_better=0, gaps=0, instances=0, fallback=0,
                          cost_before=0.0, cost_after=0.0)

    def description(self) -> str:
        return 'multi-view pseudo labels'

    def settings(self) -> dict:
        """The labeler's settings and its inputs' provenance."""
        return dict(generator='MultiViewLabeler',
                    min_baseline=self.min_baseline,
                    aux_offsets=self.aux_offsets, search=dict(self.search),
                    sigma=self.sigma,
                    min_visible=self.min_visible,
                    anchor_weight=self.anchor_weight,
                    anchor_sigma=self.anchor_sigma, max_cost=self.max_cost,
                    new_instances=self.new_instances,
                    compare_previous=self.compare_previous,
                    fill_gaps=self.fill_gaps, fallback=self.fallback,
                    pc_range=list(self.pc_range),
                    num_points=self.num_points, **self.provenance)

    def _clipped(self, labels: np.ndarray, points: np.ndarray,
                 instances: np.ndarray) -> MapElements:
        """Elements cut to the perception range and resampled."""
        box = (self.pc_range[0], self.pc_range[1], self.pc_range[3],
               self.pc_range[4])
        kept_labels, lines, owners = [], [], []
        for label, line, k in zip(labels.tolist(), points,
                                  instances.tolist()):
            for piece in clip_polyline(line, box, 1.0):
                kept_labels.append(label)
                lines.append(piece)
                owners.append(k)
        if not lines:
            return MapElements.empty(self.num_points, 3, with_instances=True)
        return MapElements(kept_labels,
                           resample_polylines(lines, self.num_points),
                           instances=owners)

    def _score(self, views: InstanceViews, k: int,
               points: np.ndarray) -> float:
        """How well an element set labels instance ``k``: the mean support
        cost of its elements plus the share of the instance's pixels in
        the frame's own view that it leaves uncovered (lower is
        better)."""
        lines = torch.from_numpy(points.astype(np.float64))
        rows = views.rows(np.full(len(points), k))
        visible = visible_points(lines, rows, views, self.min_visible)
        cost = support_costs(lines[:, None], rows, views, visible,
                             self.sigma)[:, 0].mean().item()
        dense = resample_polylines(points, 4 * self.num_points)
        return cost + 1.0 - views.coverage(dense, int(rows[0]))

    def _previous_better(self, views: InstanceViews, previous: MapElements,
                         owners: np.ndarray, moved: np.ndarray,
                         keep: np.ndarray) -> np.ndarray:
        """(F,) bool: the moved elements whose instance's previous
        elements label it better (:meth:`_score`) than they do together;
        those instances keep their previous elements."""
        worse = np.zeros(len(owners), bool)
        for k in np.unique(owners[keep]):
            before = previous.points[previous.instances == k]
            mine = keep & (owners == k)
            if len(before) and (self._score(views, k, before)
                                < self._score(views, k, moved[mine])):
                worse |= mine
                self.stats['previous_better'] += 1
        return worse

    def _gaps(self, previous: MapElements, owners: np.ndarray,
              moved: np.ndarray, keep: np.ndarray) -> MapElements:
        """The previous pieces of explained instances that lie away from
        their moved elements (median distance of their points above
        ``fill_gaps`` metres): the parts of an instance (a boundary ring
        seen in pieces) that no kept prediction covers."""
        pieces = []
        for k in np.unique(owners[keep]):
            before = previous[previous.instances == k]
            if not len(before):
                continue
            mine = resample_polylines(moved[keep & (owners == k)],
                                      4 * self.num_points).reshape(-1, 3)
            dense = resample_polylines(before.points, 4 * self.num_points)
            near = np.linalg.norm(dense[:, :, None] - mine[None, None],
                                  axis=-1).min(-1)  # (E, Q)
            away = np.median(near, axis=1) > self.fill_gaps
            if away.any():
                pieces.append(before[away])
                self.stats['gaps'] += int(away.sum())
        return MapElements.concatenate(pieces, self.num_points)

    def label_frame(self, samples: Sequence[dict], conditions: MapPrediction,
                    matches: InstanceMatches, previous: MapElements
                    ) -> MapElements:
        """Pseudo labels of one frame.

        Args:
            samples (Sequence[dict]): the frame, then its auxiliary frames
                (sample contract, 2D labels loaded).
            conditions (MapPrediction): its kept predictions
                (``matches.select`` of its prediction).
            matches (InstanceMatches): the frame's matches.
            previous (MapElements): (E, P, 3) the frame's elements in the
                previous label set, with ``instances``.

        Returns:
            MapElements: (N, P, 3) ego frame, no scores, with the instance
            id each element labels.
        """
        views = InstanceViews.from_samples(samples)
        rows = views.rows(matches.instances)
        fit = (rows >= 0) & (matches.instances != NO_INSTANCE)
        if not self.new_instances:
            new = fit & ~np.isin(matches.instances, previous.instances)
            self.stats['unlabelled'] += int(new.sum())
            fit &= ~new
        owners = matches.instances[fit]
        elements = torch.from_numpy(
            conditions.elements.points[fit].astype(np.float64))
        dense = (resample_polylines(previous.points, 4 * self.num_points)
                 if len(previous) else previous.points)
        anchors = [torch.from_numpy(
            dense[previous.instances == k].reshape(-1, 3).astype(np.float64))
            for k in owners]
        offsets, costs, start = fit_offsets(
            elements, rows[fit], views, sigma=self.sigma,
            min_visible=self.min_visible, anchors=anchors,
            anchor_weight=self.anchor_weight,
            anchor_sigma=self.anchor_sigma, **self.search)
        costs = costs.numpy()
        keep = (np.ones(len(costs), bool) if self.max_cost is None else
                costs <= self.max_cost)
        self.stats['replaced'] += int((~keep).sum())
        lines = (elements + offsets[:, None]).numpy()
        explained = owners[keep]
        kept_before = np.zeros(len(previous), bool)
        if self.compare_previous:
            worse = self._previous_better(views, previous, owners, lines,
                                          keep)
            kept_before = np.isin(previous.instances, owners[worse])
            keep &= ~worse
        gaps = (self._gaps(previous, owners, lines, keep)
                if self.fill_gaps is not None else
                MapElements.empty(self.num_points, 3, with_instances=True))
        parts = [self._clipped(views.labels[rows[fit]][keep], lines[keep],
                               owners[keep]), previous[kept_before], gaps]
        own = views.instances[(views.slots[:, 0] >= 0).any(-1)]
        self.stats['frames'] += 1
        self.stats['moved'] += int(fit.sum())
        self.stats['instances'] += len(own)
        self.stats['cost_before'] += float(start.sum())
        self.stats['cost_after'] += float(costs.sum())
        if self.fallback == 'previous':  # what no moved element explains
            backup = ~np.isin(previous.instances, explained)
            self.stats['fallback'] += len(np.unique(
                previous.instances[backup]))
            parts.append(previous[backup])
        return MapElements.concatenate(parts, self.num_points)

    def _previous_of(self, token: str) -> MapElements:
        """The frame's previous elements, with instance ids (a frame
        without elements has none to record)."""
        source = self.provenance.get('previous_labels',
                                     'the previous label set')
        if token not in self.previous:
            raise ValueError(f'not in {source}')
        previous = self.previous[token]
        if not len(previous):
            return MapElements.empty(self.num_points, previous.dims,
                                     with_instances=True)
        if previous.instances is None:
            raise ValueError(
                f'{source} records no instance ids (made before they were '
                'recorded: make it again, e.g. with tools/make_labels.py '
                'ipm)')
        return previous

    def label_scene(self, scene: SceneFrames) -> Dict[str, MapElements]:
        """Pseudo labels of every frame of a scene (each frame needs its
        predictions, matches and previous elements)."""
        out = {}
        for info in scene.infos:
            token = info['token']
            if token not in self.predictions or token not in self.matches:
                raise ValueError(f'{token}: no predictions or matches for '
                                 'this frame')
            matches = self.matches[token]
            try:
                views = [scene.sample(token)] + [
                    scene.sample(t) for t in scene.neighbours(
                        info, self.min_baseline, self.aux_offsets)]
                out[token] = self.label_frame(
                    views, matches.select(self.predictions[token]), matches,
                    self._previous_of(token))
            except (ValueError, IndexError, KeyError) as e:
                raise ValueError(f'{token}: {e}') from e
        return out
