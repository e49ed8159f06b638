"""One self-training round with the training split's GT elements standing
in for the map model's predictions: what the matcher, the MC-NeRF and the
labeler give from conditions of known quality (an analysis tool: it reads
the 3D GT, which no training path does).

    python tools/nerf_oracle.py --config MAP_CONFIG --out LABELS.json
        [--offset-xy S] [--offset-z S] [--noise S] [--drop F]
        [--spurious F] [--feature-dims C] [--conditions-out FILE]
        [--self-training SECTION_FILE]
        [--cfg-options KEY=VALUE ...]
    python tools/eval_map.py LABELS.json DIR/gt/train.json --dims 3

The round is :class:`SelfTrainingRound` with MAP_CONFIG's
``self_training`` section (where it has none, ``--self-training``'s,
default ``configs/_base_/self_training/mc_nerf_cpu.py``), its predict stage
replaced: every frame's GT elements (score 1), each moved by one random
offset (normal, ``--offset-xy`` metres in x and y, ``--offset-z`` in z),
every point by its own (normal, ``--noise`` metres in x, y and z), and
dropped with probability ``--drop``; and ``--spurious`` x as many false
elements as the frame has GT elements (rounded at random): copies of its
GT elements (offset and noised alike) moved 3 to 10 m in a random
direction in x-y, where no such element is. Instance features are a fixed
random vector per class plus per-element noise (std 0.1), so the field
tells the classes apart but not the elements. Stage outputs are kept in
``LABELS.json.round/`` and reused by a run with the same settings, as in
``tools/make_labels.py nerf``. ``--conditions-out`` writes the conditions
themselves (every frame's perturbed elements, before matching) as a label
set, to compare the round's labels with what it was given;
docs/benchmarks.md ("What the field adds") has the measured rows.
"""
import argparse
import json
import os.path as osp
import sys
import time

import numpy as np
from mmengine.config import Config, DictAction
from mmengine.registry import init_default_scope

from projects.maprf.self_training import SelfTrainingRound, with_self_training
from projects.maprf.structures import (MAP_CLASSES, MapElements, MapJSONSample,
                                       MapPrediction, dump_map_json,
                                       dump_predictions, load_map_json,
                                       load_predictions)
from projects.maprf.utils import ThreadGovernor

SELF_TRAINING = osp.normpath(osp.join(
    osp.dirname(osp.abspath(__file__)), '..', 'configs', '_base_',
    'self_training', 'mc_nerf_cpu.py'))


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--config', required=True,
                        help='a map config (its training dataset)')
    parser.add_argument('--out', required=True, help='the label set')
    parser.add_argument('--offset-xy', type=float, default=0.0,
                        help="std of each element's x and y offset, metres")
    parser.add_argument('--offset-z', type=float, default=0.0,
                        help="std of each element's z offset, metres")
    parser.add_argument('--noise', type=float, default=0.0,
                        help='std of each point\'s own offset, metres')
    parser.add_argument('--drop', type=float, default=0.0,
                        help='probability that an element is left out')
    parser.add_argument('--spurious', type=float, default=0.0,
                        help='false elements per GT element')
    parser.add_argument('--conditions-out',
                        help='write the conditions as a label set here')
    parser.add_argument('--self-training', default=SELF_TRAINING,
                        help='the self_training section where the config '
                        'has none (default: %(default)s)')
    parser.add_argument('--feature-dims', type=int, default=32)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--cfg-options', nargs='+', action=DictAction,
                        default={})
    parser.add_argument('--quiet', action='store_true')
    return parser.parse_args(argv)


def gt_predictions(gt, data_list, num_points, offset_xy=0.0, offset_z=0.0,
                   noise=0.0, drop=0.0, spurious=0.0, feature_dims=32,
                   seed=0):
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
    does."""

    def __init__(self, cfg, out, oracle, gt_file, progress=True,
                 governor=None):
        super().__init__(cfg, checkpoint='', out=out, progress=progress,
                         governor=governor)
        self.oracle = oracle
        self.gt_file = gt_file
        # the set records it was made from the GT: training refuses it
        self.extra_provenance.update(oracle=oracle)

    def predict(self) -> dict:
        settings = dict(checkpoint=osp.abspath(self.gt_file),
                        checkpoint_digest='gt', oracle=self.oracle,
                        data=self.data)
        if self.stages.done('predict', settings) is None:
            start = time.perf_counter()
            predictions = gt_predictions(
                load_map_json(self.gt_file), self.frames.data_list,
                self.frames.num_points, **self.oracle)
            dump_predictions(self.stages.path('predictions.json'),
                             predictions, meta=dict(oracle=self.oracle))
            self.stages.finish('predict', settings,
                               ['predictions.json',
                                'predictions.features.npz'],
                               self._timed('predict', dict(
                                   frames=len(predictions)), start))
        return settings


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


def main(argv=None):
    args = parse_args(argv)
    try:
        cfg = with_self_training(Config.fromfile(args.config),
                                 args.self_training)
        cfg.merge_from_dict(args.cfg_options)
        init_default_scope(cfg.get('default_scope', 'maprf'))
        dataset = cfg.train_dataloader.dataset
        gt_file = osp.join(dataset.data_root, 'gt', 'train.json')
        oracle = dict(offset_xy=args.offset_xy, offset_z=args.offset_z,
                      noise=args.noise, drop=args.drop,
                      spurious=args.spurious,
                      feature_dims=args.feature_dims, seed=args.seed)
        oracle_round = OracleRound(cfg, args.out, oracle, gt_file,
                                   not args.quiet, ThreadGovernor())
        report = oracle_round.run()
        if args.conditions_out:
            write_conditions(oracle_round, args.conditions_out)
    except (TypeError, KeyError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    print(json.dumps(report))
    print(f'written: {args.out}; its quality: python tools/eval_map.py '
          f'{args.out} {gt_file} --dims 3')


if __name__ == '__main__':
    main()
