"""One round of self-training outside the runner (paper, Algorithm 1, the
body of the loop): predict the training split with the frozen map model,
match, train the MC-NeRF, write the pseudo labels.

The round's components come from the config's ``self_training`` section
(``configs/_base_/self_training/``)::

    self_training = dict(
        matcher=dict(type='MapToRayMatcher'),           # MATCHERS
        rays=dict(aux_offsets=[-2.0, 2.0], labelled=1024, background=1024),
        nerf=dict(type='MCNeRF', ...),                  # MODELS
        nerf_train=dict(epochs=1, batch_frames=8, lr=4.5e-4, ...),
        labeler=dict(type='NeRFLabeler', ...),          # LABEL_GENERATORS
        predict=dict(batch_size=4))

Each stage writes its output atomically into ``OUT.round/`` with a record
of its settings (:class:`StageFolder`), and a round started again reuses
every stage whose settings are unchanged. No stage reads a 3D map: the map
model sees images, the matcher and the field 2D labels, calibration and
poses (and the previous label set, for the hierarchical matcher).
"""
import copy
import hashlib
import os.path as osp
import time
from mmengine.config import Config
from mmengine.runner import load_checkpoint

from ..label_generators import write_label_set
from ..registry import DATASETS, LABEL_GENERATORS, MATCHERS, MODELS
from ..structures import (data_identity, dump_predictions, load_map_json,
                          load_predictions)
from ..utils import dump_json_atomic
from .round_stages import (StageFolder, dump_matches, dump_ray_pools,
                           load_matches, load_nerf, load_ray_pools,
                           make_ray_pools, match_split, predict_split,
                           save_nerf, train_nerf)

__all__ = ['SelfTrainingRound', 'file_digest', 'load_round']


def file_digest(path: str) -> str:
    """The first 16 hex digits of a file's SHA-256 (what identifies a
    checkpoint in provenance)."""
    digest = hashlib.sha256()
    with open(path, 'rb') as f:
        for block in iter(lambda: f.read(1 << 20), b''):
            digest.update(block)
    return digest.hexdigest()[:16]


def load_round(folder: str, device: str = 'cpu'):
    """The trained MC-NeRF of a round's stage folder, with the frames'
    predictions and matches.

    Args:
        folder (str): the round's folder (``LABELS.json.round``) after its
            ``nerf`` stage.
        device (str): where the field goes.

    Returns:
        tuple: ``nerf`` (MCNeRF, eval mode), ``predictions`` and
        ``matches`` (token -> MapPrediction / InstanceMatches).

    Raises:
        FileNotFoundError: the folder has no trained field.
    """
    stages = StageFolder(folder)
    nerf = MODELS.build(copy.deepcopy(stages.settings('nerf')['nerf']))
    load_nerf(nerf.to(device), stages.path('nerf.pth'))
    return (nerf, load_predictions(stages.path('predictions.json')),
            load_matches(stages.path('matches.json')))


def _plain(cfg) -> dict:
    """A config section as plain, JSON-ready data."""
    return Config(dict(section=cfg)).to_dict()['section'] if cfg else {}


class SelfTrainingRound:
    """One round: the stages in a straight line (see the module's
    description).

    Args:
        cfg (Config): the map model's config, with a ``self_training``
            section.
        checkpoint (str): the map model's weights (the previous round's).
        out (str): the label set to write; stage outputs go to
            ``out + '.round/'``.
        round_index (int): the round's number, for provenance.
        device (str): where the map model and the field run.
        progress (bool): show progress bars.
    """

    def __init__(self, cfg: Config, checkpoint: str, out: str,
                 round_index: int = 1, device: str = 'cpu',
                 progress: bool = True):
        if 'self_training' not in cfg:
            raise ValueError('the config has no self_training section '
                             '(configs/_base_/self_training/)')
        self.cfg = cfg
        self.spec = _plain(cfg.self_training)
        self.checkpoint = checkpoint
        self.out = out
        self.round_index = round_index
        self.device = device
        self.progress = progress
        self.stages = StageFolder(out + '.round')
        self.report = dict(round=round_index, stages={})
        self.frames = self._dataset(pipeline=[], load_images=False,
                                    load_labels2d=True, test_mode=False)
        self.data = dict(data_root=osp.abspath(self.frames.data_root),
                         split=self.frames.split,
                         source=data_identity(self.frames.data_meta))

    def _dataset(self, **overrides):
        base = copy.deepcopy(self.cfg.train_dataloader.dataset)
        return DATASETS.build(dict(base, label_file=None, label_expect=None,
                                   **overrides))

    def _timed(self, name, report, start):
        report = dict(report, seconds=round(time.perf_counter() - start, 1))
        self.report['stages'][name] = report
        return report

    def predict(self) -> dict:
        """Stage 1: the map model's predictions of the training split, with
        instance features (``predictions.json`` + ``.features.npz``)."""
        settings = dict(checkpoint=osp.abspath(self.checkpoint),
                        checkpoint_digest=file_digest(self.checkpoint),
                        model=_plain(self.cfg.model), data=self.data)
        file = 'predictions.json'
        if self.stages.done('predict', settings) is None:
            start = time.perf_counter()
            model = MODELS.build(copy.deepcopy(self.cfg.model))
            load_checkpoint(model, self.checkpoint, map_location='cpu',
                            logger='silent')
            model.to(self.device)
            images = self._dataset(
                pipeline=copy.deepcopy(
                    self.cfg.test_dataloader.dataset.pipeline),
                load_labels2d=False, test_mode=True)
            predictions = predict_split(
                model, images, self.spec.get('predict', {}).get(
                    'batch_size', 4), self.progress)
            dump_predictions(self.stages.path(file), predictions.values(),
                             meta=dict(checkpoint=settings['checkpoint']))
            self.stages.finish('predict', settings,
                               [file, 'predictions.features.npz'],
                               self._timed('predict', dict(
                                   frames=len(predictions),
                                   elements=sum(len(p.elements) for p in
                                                predictions.values())),
                                   start))
        return settings

    def match(self, predict: dict) -> dict:
        """Stage 2: the matcher's kept predictions (``matches.json``)."""
        matcher = MATCHERS.build(copy.deepcopy(self.spec['matcher']))
        label_file = self.cfg.train_dataloader.dataset.get('label_file')
        settings = dict(predict=predict, matcher=matcher.settings(),
                        label_file=label_file if matcher.needs_labels
                        else None)
        if self.stages.done('match', settings) is None:
            start = time.perf_counter()
            labels = None
            if matcher.needs_labels and label_file:
                num_points = self.frames.num_points
                labels = {t: s.to_elements(num_points) for t, s in
                          load_map_json(label_file).samples.items()}
            matches = match_split(
                matcher, self.frames,
                load_predictions(self.stages.path('predictions.json')),
                labels, self.progress)
            dump_matches(self.stages.path('matches.json'), matches,
                         dict(matcher=matcher.settings()))
            self.stages.finish('match', settings, ['matches.json'],
                               self._timed('match', dict(
                                   kept=sum(len(m) for m in
                                            matches.values()),
                                   predictions=sum(m.num_predictions for m
                                                   in matches.values())),
                                   start))
        return settings

    def rays(self) -> dict:
        """Stage 3: every frame's training rays (``rays.npz``)."""
        spec = {**dict(aux_offsets=[-2.0, 2.0], labelled=1024,
                       background=1024, tolerance=0.25, seed=0),
                **self.spec.get('rays', {})}
        settings = dict(data=self.data, rays=spec)
        if self.stages.done('rays', settings) is None:
            start = time.perf_counter()
            pools = dict(make_ray_pools(
                self.frames, spec['aux_offsets'], spec['labelled'],
                spec['background'], spec['tolerance'], spec['seed'],
                self.progress))
            dump_ray_pools(self.stages.path('rays.npz'), pools)
            self.stages.finish('rays', settings, ['rays.npz'], self._timed(
                'rays', dict(frames=len(pools), rays=sum(
                    len(p) for p in pools.values())), start))
        return settings

    def _nerf(self):
        """The untrained field, its instance width from the predictions."""
        predictions = load_predictions(self.stages.path('predictions.json'))
        dims = next((p.instance_features.shape[1]
                     for p in predictions.values()
                     if p.instance_features is not None), None)
        nerf_cfg = dict(copy.deepcopy(self.spec['nerf']))
        nerf_cfg.setdefault('instance_dims', dims)
        return MODELS.build(nerf_cfg).to(self.device), nerf_cfg

    def _conditions(self):
        """token -> the frame's kept predictions."""
        predictions = load_predictions(self.stages.path('predictions.json'))
        matches = load_matches(self.stages.path('matches.json'))
        return {t: m.select(predictions[t]) for t, m in matches.items()}

    def train(self, match: dict, rays: dict) -> dict:
        """Stage 4: the MC-NeRF over the whole split (``nerf.pth``)."""
        nerf, nerf_cfg = self._nerf()
        train_cfg = dict(self.spec.get('nerf_train', {}))
        settings = dict(match=match, rays=rays, nerf=nerf_cfg,
                        nerf_train=train_cfg)
        if self.stages.done('nerf', settings) is None:
            start = time.perf_counter()
            report = train_nerf(
                nerf, load_ray_pools(self.stages.path('rays.npz')),
                self._conditions(), progress=self.progress, **train_cfg)
            save_nerf(nerf, self.stages.path('nerf.pth'))
            self.stages.finish('nerf', settings, ['nerf.pth'],
                               self._timed('nerf', report, start))
        return settings

    def label(self, nerf_settings: dict) -> dict:
        """Stage 5: the pseudo labels (the label set ``out``, written scene
        by scene with :func:`write_label_set`)."""
        nerf, predictions, matches = load_round(self.stages.root,
                                                self.device)
        provenance = dict(
            round=self.round_index,
            map_checkpoint=nerf_settings['match']['predict']['checkpoint'],
            map_checkpoint_digest=nerf_settings['match']['predict'][
                'checkpoint_digest'],
            matcher=nerf_settings['match']['matcher'],
            nerf=nerf_settings['nerf'], nerf_train=nerf_settings[
                'nerf_train'], rays=nerf_settings['rays']['rays'])
        labeler = LABEL_GENERATORS.build(
            copy.deepcopy(self.spec['labeler']),
            default_args=dict(nerf=nerf, predictions=predictions,
                              matches=matches, provenance=provenance))
        settings = dict(nerf=nerf_settings, labeler=labeler.settings())
        if self.stages.done('label', settings) is None or not osp.isfile(
                self.out):
            start = time.perf_counter()
            stats = write_label_set(labeler, self.frames, self.out,
                                    self.frames.split,
                                    progress=self.progress,
                                    extra=dict(round=self.round_index))
            # the labeler's ray and instance counts, the set's frames
            report = {**labeler.stats, 'frames': stats['frames'],
                      'elements': stats['elements']}
            self.stages.finish('label', settings, [],
                               self._timed('label', report, start))
        return settings

    def run(self) -> dict:
        """All stages, each reused where an earlier run made it with the
        same settings.

        Returns:
            dict: ``round`` and per stage run now its report (counts and
            ``seconds``); written to ``OUT.round/report.json`` too.
        """
        predict = self.predict()
        match = self.match(predict)
        rays = self.rays()
        self.label(self.train(match, rays))
        dump_json_atomic(self.report, self.stages.path('report.json'),
                         indent=1)
        return self.report

