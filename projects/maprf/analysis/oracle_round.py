"""The oracle round: one self-training round with the training split's GT
elements standing in for the map model's predictions, to measure what the
matcher, the MC-NeRF and the labeler give from conditions of known quality
(``tools/nerf_oracle.py``). It reads the 3D GT, which no training path
does; the label set it writes records ``oracle``, so training refuses it.

The conditions: every frame's GT elements (score 1), their points moved
along the rays from the frame's mean camera centre to ``ray_scale`` x
their distance from it (so still on the frame's own rays, near enough: a
ground element 1.5 m below the cameras at 2 / 3 is 0.5 m too high, at 1.2
0.3 m too low and 20 % too far), each moved by one
random offset (normal, ``offset_xy`` metres in x and y, ``offset_z`` in z),
every point by its own (normal, ``noise`` metres in x, y and z), and
dropped with probability ``drop``; and ``spurious`` x as many false
elements as the frame has GT elements (rounded at random): copies of its
GT elements (offset and noised alike) moved 3 to 10 m in a random
direction in x-y, where no such element is. Instance features are a fixed
random vector per class plus per-element noise (std 0.1), so the field
tells the classes apart but not the elements.
"""
import os.path as osp
import time

import numpy as np

from ..evaluation import load_gt
from ..self_training import SelfTrainingRound
from ..self_training.stages import load_matches
from ..structures import (MAP_CLASSES, MapElements, MapJSONSample,
                          MapPrediction, dump_map_json, dump_predictions,
                          load_predictions)

__all__ = ['OracleRound', 'gt_predictions', 'keep_rates', 'write_conditions']


def gt_predictions(gt, data_list, num_points, offset_xy=0.0, offset_z=0.0,
                   noise=0.0, drop=0.0, spurious=0.0, feature_dims=32,
                   seed=0, ray_scale=1.0):
    """The GT elements of every frame as predictions (see the module's
    description).

    Args:
        gt (MapJSON): the split's GT.
        data_list (list[dict]): the frames' infos (``token``).
        num_points (int): P.
        offset_xy (float): std of each element's x and y offset, metres.
        offset_z (float): std of each element's z offset, metres.
        noise (float): std of each point's own offset, metres.
        drop (float): probability of leaving an element out.
        spurious (float): false elements per GT element (see the
            module's description).
        feature_dims (int): C of the instance features.
        seed (int): the random seed.
        ray_scale (float): the points' distance from the frame's mean
            camera centre (ego frame), times their true one (1: none).

    Returns:
        list[MapPrediction]: one per frame, scores 1, (N, P, 3) ego frame.
    """
    rng = np.random.default_rng(seed)
    per_class = rng.normal(size=(len(MAP_CLASSES), feature_dims)).astype(
        np.float32)
    out = []
    for info in data_list:
        token = info['token']
        if token not in gt.samples:
            raise ValueError(f'{token}: not in the GT file')
        elements = gt.samples[token].to_elements(num_points)
        keep = rng.random(len(elements)) >= drop
        points = elements.points.copy()
        if ray_scale != 1.0:
            centre = np.mean([np.asarray(cam['cam2ego'])[:3, 3]
                              for cam in info['cams']], axis=0)
            points = centre + ray_scale * (points - centre)
        if offset_xy:
            points[..., :2] += rng.normal(scale=offset_xy,
                                          size=(len(points), 1, 2))
        if offset_z:
            points[..., 2] += rng.normal(scale=offset_z,
                                         size=(len(points), 1))
        if noise:
            points += rng.normal(scale=noise, size=points.shape)
        count = int(rng.poisson(spurious * len(points))) if (
            spurious and len(points)) else 0
        copies = rng.integers(0, max(len(points), 1), count)
        angle = rng.uniform(0, 2 * np.pi, count)
        shift = rng.uniform(3.0, 10.0, count)
        false = points[copies].copy()
        false[..., 0] += (shift * np.cos(angle))[:, None]
        false[..., 1] += (shift * np.sin(angle))[:, None]
        points = np.concatenate([points[keep], false])
        labels = np.concatenate([elements.labels[keep],
                                 elements.labels[copies]])
        features = per_class[labels] + 0.1 * rng.normal(
            size=(len(labels), feature_dims)).astype(np.float32)
        out.append(MapPrediction(token, MapElements(
            labels, points, np.ones(len(labels), np.float32)), features))
    return out


class OracleRound(SelfTrainingRound):
    """A round whose predictions are the GT elements (``oracle``: the
    arguments of :func:`gt_predictions` but the GT and frames), its long
    stages stepping ``governor`` (a :class:`ThreadGovernor`) as a round
    does (the match and label stages only where they fork no scene
    workers, ``scene_workers=1``)."""

    def __init__(self, cfg, out, oracle, gt_file, previous_labels=None,
                 progress=True, governor=None):
        super().__init__(cfg, checkpoint='', out=out,
                         previous_labels=previous_labels, progress=progress,
                         governor=governor)
        self.oracle = oracle
        self.gt_file = gt_file
        # read here: the round's stages run in the weak-supervision scope
        self.gt = load_gt(gt_file)
        # the set records it was made from the GT: training refuses it
        self.extra_provenance.update(oracle=oracle)

    def predict(self) -> dict:
        settings = dict(checkpoint=osp.abspath(self.gt_file),
                        checkpoint_digest='gt', oracle=self.oracle,
                        data=self.data)
        if self.stages.done('predict', settings) is None:
            start = time.perf_counter()
            predictions = gt_predictions(
                self.gt, self.frames.data_list,
                self.frames.num_points, **self.oracle)
            dump_predictions(self.stages.path('predictions.json'),
                             predictions, meta=dict(oracle=self.oracle))
            self.stages.finish('predict', settings,
                               ['predictions.json',
                                'predictions.features.npz'],
                               self.timed('predict', dict(
                                   frames=len(predictions)), start))
        return settings


def keep_rates(oracle_round: OracleRound) -> dict:
    """What the round's matcher kept of its conditions, per class.

    Args:
        oracle_round (OracleRound): a round after its ``match`` stage.

    Returns:
        dict: class name -> ``kept``, ``conditions`` and ``rate`` (kept /
        conditions), and ``all`` alike.
    """
    predictions = load_predictions(
        oracle_round.stages.path('predictions.json'))
    matches = load_matches(oracle_round.stages.path('matches.json'))
    kept = np.zeros(len(MAP_CLASSES), np.int64)
    total = np.zeros(len(MAP_CLASSES), np.int64)
    for token, prediction in predictions.items():
        labels = prediction.elements.labels
        np.add.at(total, labels, 1)
        np.add.at(kept, labels[matches[token].kept], 1)
    rows = dict(zip(MAP_CLASSES, zip(kept, total)))
    rows['all'] = (kept.sum(), total.sum())
    return {name: dict(kept=int(k), conditions=int(n),
                       rate=round(float(k / max(n, 1)), 4))
            for name, (k, n) in rows.items()}


def write_conditions(oracle_round: OracleRound, path: str) -> None:
    """The round's conditions (its predictions file, scores dropped) as
    a label set, atomically."""
    predictions = load_predictions(
        oracle_round.stages.path('predictions.json'))
    dump_map_json(path, [MapJSONSample.from_elements(
        token, MapElements(p.elements.labels, p.elements.points))
                         for token, p in predictions.items()],
                  meta=dict(label_set='oracle_conditions',
                            oracle=oracle_round.oracle), with_scores=False)
