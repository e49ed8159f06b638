"""One self-training round with the training split's GT elements standing
in for the map model's predictions: what the matcher, the MC-NeRF and the
labeler give from conditions of known quality (an analysis tool: it reads
the 3D GT, which no training path does).

    python tools/nerf_oracle.py --config MAP_CONFIG --out LABELS.json
        [--offset-xy S] [--offset-z S] [--noise S] [--drop F]
        [--spurious F] [--ray-scale S] [--feature-dims C]
        [--conditions-out FILE] [--self-training SECTION_FILE]
        [--previous-labels LABELS] [--match-only]
        [--cfg-options KEY=VALUE ...]
    python tools/eval_map.py LABELS.json DIR/gt/train.json --dims 3

The round is :class:`OracleRound`
(``projects/maprf/analysis/oracle_round.py``, which describes the
conditions): :class:`SelfTrainingRound` with MAP_CONFIG's
``self_training`` section (where it has none, ``--self-training``'s,
default ``configs/_base_/self_training/mc_nerf_cpu.py``), its predict stage
replaced by the GT elements, perturbed by ``--offset-xy``, ``--offset-z``,
``--noise``, ``--drop``, ``--spurious`` and ``--ray-scale``. Stage
outputs are kept in
``LABELS.json.round/`` and reused by a run with the same settings, as in
``tools/make_labels.py nerf``. ``--conditions-out`` writes the conditions
themselves (every frame's perturbed elements, before matching) as a label
set, to compare the round's labels with what it was given;
docs/benchmarks.md ("What the field adds") has the measured rows.
``--previous-labels`` is the label set the round treats as the previous
round's (the frames' IPM labels, ``tools/make_labels.py ipm``): the
hierarchical matcher and the multi-view labeler read it.
``--match-only`` stops after the matching stage and prints, per class,
how many of the conditions the matcher kept (``keep_rates``) with the
stages' report (``seconds``: the matching stage's time).
"""
import argparse
import json
import os.path as osp
import sys

from mmengine.config import Config, DictAction
from mmengine.registry import init_default_scope

from projects.maprf.analysis import OracleRound, keep_rates, write_conditions
from projects.maprf.data_preparation import prepare_data_roots
from projects.maprf.self_training import with_self_training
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
    parser.add_argument('--ray-scale', type=float, default=1.0,
                        help="each element's distance from the frame's "
                        'mean camera centre along its rays, times the '
                        'true one')
    parser.add_argument('--match-only', action='store_true',
                        help='stop after matching; print the keep rates')
    parser.add_argument('--previous-labels',
                        help='the label set standing for the previous '
                        "round's (for a matcher or labeler that reads it)")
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


def main(argv=None):
    args = parse_args(argv)
    try:
        cfg = with_self_training(Config.fromfile(args.config),
                                 args.self_training)
        cfg.merge_from_dict(args.cfg_options)
        init_default_scope(cfg.get('default_scope', 'maprf'))
        prepare_data_roots(cfg)
        dataset = cfg.train_dataloader.dataset
        gt_file = osp.join(dataset.data_root, 'gt', 'train.json')
        oracle = dict(offset_xy=args.offset_xy, offset_z=args.offset_z,
                      noise=args.noise, drop=args.drop,
                      spurious=args.spurious, ray_scale=args.ray_scale,
                      feature_dims=args.feature_dims, seed=args.seed)
        oracle_round = OracleRound(cfg, args.out, oracle, gt_file,
                                   args.previous_labels, not args.quiet,
                                   ThreadGovernor())
        if args.match_only:
            oracle_round.match(oracle_round.predict())
            print(json.dumps(dict(oracle_round.report,
                                  keep_rates=keep_rates(oracle_round))))
            return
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
