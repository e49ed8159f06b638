"""Test a checkpoint: ``python tools/test.py CONFIG CHECKPOINT [options]``.

Reports the config's test metrics (Chamfer AP, BEV and 3D) and, with
``--out``, writes the predictions as map JSON.
"""
import argparse

from mmengine.runner import Runner

from projects.maprf.compat import finish_dist
from projects.maprf.data_preparation import prepare_data_roots
from projects.maprf.utils import add_runner_arguments, load_runner_config


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Test a MapRF checkpoint.')
    add_runner_arguments(parser)
    parser.add_argument('checkpoint', help='checkpoint file')
    parser.add_argument(
        '--out', help='write the predictions to this map JSON file')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    cfg = load_runner_config(args)
    cfg.load_from = args.checkpoint
    if args.out:
        evaluators = cfg.test_evaluator if isinstance(
            cfg.test_evaluator, list) else [cfg.test_evaluator]
        chamfer = [e for e in evaluators if e['type'] == 'ChamferAPMetric']
        if not chamfer:
            raise SystemExit('--out needs a ChamferAPMetric in the '
                             "config's test_evaluator")
        chamfer[0]['prediction_file'] = args.out
    prepare_data_roots(cfg)
    Runner.from_cfg(cfg).test()
    finish_dist()


if __name__ == '__main__':
    main()
