"""One round of self-training outside the runner (paper, Algorithm 1, the
body of the loop): predict the training split with the frozen map model,
match, train the MC-NeRF, write the pseudo labels (a labeler without a
field, :class:`PredictionLabeler`, skips the rays and the MC-NeRF).

The round's components and settings come from the config's
``self_training`` section (:class:`SelfTrainingSettings`,
``configs/_base_/self_training/``).

Each stage writes its output atomically into ``OUT.round/`` with a record
of its settings (:class:`StageFolder`), and a round started again reuses
every stage whose settings are unchanged. The processes of a distributed
run share a round without a barrier: every rank predicts and labels its
share of the scenes (rank 0 gathers them; :func:`write_label_set`), rank 0
matches, draws the rays and trains the MC-NeRF while the others poll for
the stage records. A single process shares its match and label stages
by scene with the config's ``scene_workers`` forked processes
(:func:`scene_workers`: by default one per core, at most 8; a field on
a GPU labels in the process). No stage reads a 3D map (each runs in the
weak-supervision scope, where a GT read raises): the map model sees
images, the matcher and the field 2D labels, calibration and poses
(and the previous round's label set, given as an argument, for the
hierarchical matcher).
"""
import copy
import functools
import json
import os
import os.path as osp
import time
from typing import Optional

import torch
from mmengine.config import Config
from mmengine.runner import load_checkpoint
from torch.utils.data import Subset

from ..label_generators import write_label_set
from ..registry import DATASETS, LABEL_GENERATORS, MATCHERS, MODELS
from ..structures import (data_identity, dump_predictions, features_file,
                          load_map_json, load_predictions, weak_label_problem)
from ..utils import (ThreadGovernor, dump_json_atomic, file_digest,
                     scene_workers, wait_until, weak_supervision)
from .round_outputs import load_round
from .settings import SelfTrainingSettings, plain_section
from .stages import (StageFolder, dump_matches, dump_ray_pools, load_matches,
                     load_ray_pools, make_ray_pools, match_split,
                     predict_split, save_nerf, train_nerf)

__all__ = ['SelfTrainingRound']


def _weak_stage(method):
    """A round's stage, run in the weak-supervision scope: a GT read in it
    raises :class:`GTAccessError`."""
    @functools.wraps(method)
    def stage(self, *args, **kwargs):
        with weak_supervision(f'self-training round {self.round_index}'):
            return method(self, *args, **kwargs)
    return stage


def _jsonable(data):
    """``data`` as it reads back from JSON (tuples become lists)."""
    return json.loads(json.dumps(data))


def _meta_of(path: str) -> dict:
    """The ``meta`` of a map JSON file, {} where there is none yet."""
    return load_map_json(path).meta if osp.isfile(path) else {}


class SelfTrainingRound:
    """One round: the stages in a straight line (see the module's
    description).

    Args:
        cfg (Config): the map model's config, with a ``self_training``
            section.
        checkpoint (str): the map model's weights (the previous round's).
        out (str): the label set to write; stage outputs go to
            ``out + '.round/'``.
        previous_labels (str, optional): the label set the map model was
            trained on (the previous round's), for a matcher that compares
            with it (``needs_labels``: :class:`HierarchicalMatcher`).
        round_index (int): the round's number, for provenance.
        device (str): where the map model and the field run.
        progress (bool): show progress bars.
        rank (int): this process's rank in a distributed run.
        world_size (int): the run's number of processes.
        governor (ThreadGovernor, optional): fits torch's threads to the
            load during prediction, the field's training and labelling
            (the runner's, in a training run).
    """

    def __init__(self, cfg: Config, checkpoint: str, out: str,
                 previous_labels: Optional[str] = None,
                 round_index: int = 1, device: str = 'cpu',
                 progress: bool = True, rank: int = 0, world_size: int = 1,
                 governor: Optional[ThreadGovernor] = None):
        self.cfg = cfg
        self.settings = SelfTrainingSettings.from_config(
            cfg.get('self_training'))
        self.checkpoint = checkpoint
        self.out = out
        self.previous_labels = previous_labels
        self.round_index = round_index
        #: further provenance of the label set (an analysis round records
        #: here what it read, e.g. ``oracle``, so training refuses it)
        self.extra_provenance = dict(round=round_index)
        self.device = device
        self.progress = progress and rank == 0
        self.rank, self.world_size = rank, world_size
        #: the processes of the match and label stages (one process's)
        self.workers = scene_workers(cfg.get('scene_workers')) \
            if world_size == 1 else 1
        self.governor = governor
        self.stages = StageFolder(out + '.round')
        #: label file -> its elements by token, read once
        self._previous = {}
        self.report = dict(round=round_index, stages={}, reused={})
        self.frames = self._dataset(pipeline=[], load_images=False,
                                    load_labels2d=True, test_mode=False)
        self.data = dict(data_root=osp.abspath(self.frames.data_root),
                         split=self.frames.split,
                         source=data_identity(self.frames.data_meta))

    def _dataset(self, **overrides):
        base = copy.deepcopy(self.cfg.train_dataloader.dataset)
        return DATASETS.build(dict(base, label_file=None, label_expect=None,
                                   **overrides))

    def _reused(self, stage: str, settings: dict) -> bool:
        """Whether an earlier run finished a stage with these settings;
        its report then goes to this run's ``reused``."""
        earlier = self.stages.done(stage, settings)
        if earlier is not None:
            self.report['reused'][stage] = earlier
        return earlier is not None

    def _todo(self, stage: str, settings: dict) -> bool:
        """Whether this process runs a stage now: rank 0 where it is not
        done yet; the other ranks wait for its record and never run it."""
        if self.rank == 0:
            return not self._reused(stage, settings)
        wait_until(lambda: self.stages.done(stage, settings) is not None,
                   f'stage {stage!r} of {self.stages.root} (rank 0)')
        return False

    def timed(self, name: str, report: dict, start: float) -> dict:
        """Stage ``name``'s report with its ``seconds`` since ``start``
        (a ``time.perf_counter`` reading), recorded in the round's report."""
        report = dict(report, seconds=round(time.perf_counter() - start, 1))
        self.report['stages'][name] = report
        return report

    def _predict_share(self, settings: dict) -> dict:
        """This rank's predictions: every frame of its share of the scenes
        (all of them in a single process)."""
        model = MODELS.build(copy.deepcopy(self.cfg.model))
        load_checkpoint(model, self.checkpoint, map_location='cpu',
                        logger='silent')
        model.to(self.device)
        # the test pipeline (images only), else the training one
        loader = self.cfg.get('test_dataloader') or self.cfg.train_dataloader
        images = self._dataset(
            pipeline=copy.deepcopy(loader.dataset.pipeline),
            load_labels2d=False, test_mode=True)
        if self.world_size > 1:
            scenes = list(dict.fromkeys(
                info['scene'] for info in images.data_list))
            mine = set(scenes[self.rank::self.world_size])
            images = Subset(images, [i for i, info in enumerate(
                images.data_list) if info['scene'] in mine])
        return predict_split(model, images,
                             self.settings.predict.batch_size,
                             self.progress, self.governor)

    @_weak_stage
    def predict(self) -> dict:
        """Stage 1: the map model's predictions of the training split, with
        instance features (``predictions.json`` + ``.features.npz``). In a
        distributed run every rank predicts its share of the scenes into
        ``predictions.rank<k>.json`` and rank 0 gathers them."""
        settings = dict(checkpoint=osp.abspath(self.checkpoint),
                        checkpoint_digest=file_digest(self.checkpoint),
                        model=plain_section(self.cfg.model), data=self.data)
        file = 'predictions.json'
        if self._reused('predict', settings):
            return settings
        start = time.perf_counter()
        shard = dict(settings=settings, world_size=self.world_size)
        if self.world_size > 1:
            mine = self.stages.path(f'predictions.rank{self.rank}.json')
            if _meta_of(mine).get('shard') != _jsonable(shard):
                dump_predictions(mine, self._predict_share(settings).values(),
                                 meta=dict(shard=shard))
            if self.rank != 0:
                self._todo('predict', settings)  # waits for rank 0
                return settings
            files = [self.stages.path(f'predictions.rank{k}.json')
                     for k in range(self.world_size)]
            wait_until(lambda: all(_meta_of(f).get('shard')
                                   == _jsonable(shard) for f in files),
                       'the other ranks\' predictions')
            gathered = {}
            for f in files:
                gathered.update(load_predictions(f))
            predictions = {info['token']: gathered[info['token']]
                           for info in self.frames.data_list}
        else:
            predictions = self._predict_share(settings)
        dump_predictions(self.stages.path(file), predictions.values(),
                         meta=dict(checkpoint=settings['checkpoint']))
        self.stages.finish('predict', settings,
                           [file, 'predictions.features.npz'],
                           self.timed('predict', dict(
                               frames=len(predictions),
                               elements=sum(len(p.elements) for p in
                                            predictions.values())), start))
        if self.world_size > 1:  # the shares are in predictions.json now
            for f in files:
                for path in (f, features_file(f)):
                    if osp.isfile(path):
                        os.remove(path)
        return settings

    def _previous_file(self, user: str, how: str) -> str:
        """The previous round's label set, which ``user`` ``how`` reads
        it (an error where the round was given none)."""
        if not self.previous_labels:
            raise ValueError(f'{user} {how} the previous round\'s label '
                             'set: give the round its previous_labels')
        return self.previous_labels

    def _previous_elements(self, label_file: str) -> dict:
        """token -> MapElements of the previous label set (refused where
        its provenance says it may not feed a round; read once)."""
        if label_file not in self._previous:
            previous = load_map_json(label_file)
            problem = weak_label_problem(previous.meta)
            if problem:
                raise ValueError(f'{label_file}: the previous round\'s '
                                 f'label set may not feed a round: {problem}')
            num_points = self.frames.num_points
            self._previous[label_file] = {
                t: s.to_elements(num_points)
                for t, s in previous.samples.items()}
        return self._previous[label_file]

    def _check_previous(self):
        """Before the first stage: a labeler that reads the previous label
        set's instance ids gets a set that has them."""
        labeler_type = self._labeler_type()
        if not labeler_type.needs_previous:
            return
        label_file = self._previous_file(labeler_type.__name__,
                                         'labels from')
        with weak_supervision(f'self-training round {self.round_index}'):
            elements = self._previous_elements(label_file)
        bare = next((t for t, e in elements.items()
                     if len(e) and e.instances is None), None)
        if bare is not None:
            raise ValueError(
                f'{label_file}: {labeler_type.__name__} reads the instance '
                f'id of every element, and {bare!r} records none (a set '
                'made before they were recorded: make it again, e.g. with '
                'tools/make_labels.py ipm)')

    @_weak_stage
    def match(self, predict: dict) -> dict:
        """Stage 2: the matcher's kept predictions (``matches.json``)."""
        matcher = MATCHERS.build(copy.deepcopy(self.settings.matcher))
        label_file = (self._previous_file(type(matcher).__name__,
                                          'matches against')
                      if matcher.needs_labels else None)
        settings = dict(predict=predict, matcher=matcher.settings(),
                        label_file=label_file)
        if matcher.needs_views:  # where its auxiliary frames are
            rays = self.settings.rays
            settings.update(views=dict(aux_offsets=list(rays.aux_offsets),
                                       tolerance=rays.tolerance,
                                       min_baseline=rays.min_baseline))
        if self._todo('match', settings):
            start = time.perf_counter()
            labels = (self._previous_elements(label_file)
                      if matcher.needs_labels else None)
            matches = match_split(
                matcher, self.frames,
                load_predictions(self.stages.path('predictions.json')),
                labels, self.progress, self.settings.rays, self.workers)
            dump_matches(self.stages.path('matches.json'), matches,
                         dict(matcher=matcher.settings()))
            counts = dict(
                kept=sum(len(m) for m in matches.values()),
                predictions=sum(m.num_predictions for m in matches.values()))
            self.stages.finish('match', settings, ['matches.json'],
                               self.timed('match', counts, start))
        return settings

    @_weak_stage
    def rays(self) -> dict:
        """Stage 3: every frame's training rays (``rays.npz``)."""
        settings = dict(data=self.data, rays=self.settings.rays.to_dict())
        if self._todo('rays', settings):
            start = time.perf_counter()
            pools = dict(make_ray_pools(self.frames, self.settings.rays,
                                        self.progress))
            dump_ray_pools(self.stages.path('rays.npz'), pools)
            self.stages.finish('rays', settings, ['rays.npz'], self.timed(
                'rays', dict(frames=len(pools), rays=sum(
                    len(p) for p in pools.values())), start))
        return settings

    def _nerf(self):
        """The untrained field, its instance width from the predictions,
        initialised from ``nerf_train.seed`` without touching
        the process's random state: a round run again, or resumed in
        another process, trains the same field."""
        predictions = load_predictions(self.stages.path('predictions.json'))
        dims = next((p.instance_features.shape[1]
                     for p in predictions.values()
                     if p.instance_features is not None), None)
        if not self.settings.nerf:
            raise ValueError(f'{self.settings.labeler["type"]} reads a '
                             'field: the config\'s self_training.nerf is '
                             'not set')
        nerf_cfg = copy.deepcopy(self.settings.nerf)
        nerf_cfg.setdefault('instance_dims', dims)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.settings.nerf_train.seed)
            nerf = MODELS.build(nerf_cfg)
        return nerf.to(self.device), nerf_cfg

    def _conditions(self):
        """token -> the frame's kept predictions."""
        predictions = load_predictions(self.stages.path('predictions.json'))
        matches = load_matches(self.stages.path('matches.json'))
        return {t: m.select(predictions[t]) for t, m in matches.items()}

    @_weak_stage
    def train(self, match: dict, rays: dict) -> dict:
        """Stage 4: the MC-NeRF over the whole split (``nerf.pth``)."""
        nerf, nerf_cfg = self._nerf()
        settings = dict(match=match, rays=rays, nerf=nerf_cfg,
                        nerf_train=self.settings.nerf_train.to_dict())
        if self._todo('nerf', settings):
            start = time.perf_counter()
            report = train_nerf(
                nerf, load_ray_pools(self.stages.path('rays.npz')),
                self._conditions(), self.settings.nerf_train,
                progress=self.progress, governor=self.governor)
            save_nerf(nerf, self.stages.path('nerf.pth'))
            self.stages.finish('nerf', settings, ['nerf.pth'],
                               self.timed('nerf', report, start))
        return settings

    def _labeler_type(self):
        """The labeler's class (its ``needs_nerf`` says whether the round
        trains a field)."""
        return LABEL_GENERATORS.get(self.settings.labeler['type'])

    @_weak_stage
    def label(self, before: dict) -> dict:
        """Stage 5: the pseudo labels (the label set ``out``, written scene
        by scene with :func:`write_label_set`).

        Args:
            before (dict): the settings of the stage before: the field's
                (``nerf``), or the matcher's for a labeler without a field.
        """
        match = before.get('match', before)
        predict = match['predict']
        provenance = dict(
            round=self.round_index, map_checkpoint=predict['checkpoint'],
            map_checkpoint_digest=predict['checkpoint_digest'],
            matcher=match['matcher'])
        labeler_type = self._labeler_type()
        if labeler_type.needs_nerf:
            nerf, predictions, matches = load_round(self.stages.root,
                                                    self.device)
            provenance.update(nerf=before['nerf'],
                              nerf_train=before['nerf_train'],
                              rays=before['rays']['rays'])
            inputs = dict(nerf=nerf)
        else:
            predictions = load_predictions(
                self.stages.path('predictions.json'))
            matches = load_matches(self.stages.path('matches.json'))
            inputs = {}
        if labeler_type.needs_previous:
            label_file = self._previous_file(labeler_type.__name__,
                                             'labels from')
            provenance.update(previous_labels=osp.abspath(label_file),
                              previous_labels_digest=file_digest(label_file))
            inputs['previous'] = self._previous_elements(label_file)
        labeler = LABEL_GENERATORS.build(
            copy.deepcopy(self.settings.labeler),
            default_args=dict(inputs, predictions=predictions,
                              matches=matches, provenance=provenance))
        settings = dict(nerf=before, labeler=labeler.settings())
        # a forked worker may not use the CUDA this process has used
        workers = 1 if labeler_type.needs_nerf and torch.device(
            self.device).type != 'cpu' else self.workers
        if not osp.isfile(self.out) or not self._reused('label', settings):
            start = time.perf_counter()
            stats = write_label_set(labeler, self.frames, self.out,
                                    self.frames.split,
                                    progress=self.progress, rank=self.rank,
                                    world_size=self.world_size,
                                    extra=self.extra_provenance,
                                    governor=self.governor,
                                    workers=workers)
            if self.rank != 0:
                return settings
            # the labeler's counts, the set's frames
            report = {**labeler.stats, 'frames': stats['frames'],
                      'elements': stats['elements']}
            self.stages.finish('label', settings, [],
                               self.timed('label', report, start))
        return settings

    def run(self) -> dict:
        """All stages, each reused where an earlier run made it with the
        same settings (a labeler that reads the previous label set's
        instance ids is checked against it first).

        Returns:
            dict: ``round``; ``stages``: per stage run now its report
            (counts and ``seconds``); ``reused``: per stage an earlier run
            made, the report it recorded then. Written to
            ``OUT.round/report.json`` too.
        """
        self._check_previous()
        predict = self.predict()
        match = self.match(predict)
        if self._labeler_type().needs_nerf:
            self.label(self.train(match, self.rays()))
        else:  # labels from the kept predictions themselves
            self.label(match)
        if self.rank == 0:
            dump_json_atomic(self.report, self.stages.path('report.json'),
                             indent=1)
        return self.report
