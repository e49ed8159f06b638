"""Train a MapRF model: ``python tools/train.py CONFIG [options]``."""
import argparse

from mmengine.runner import Runner

from projects.maprf.compat import finish_dist
from projects.maprf.data_preparation import prepare_data_roots
from projects.maprf.engine import prepare_label_set
from projects.maprf.utils import add_runner_arguments, load_runner_config


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Train a MapRF model.')
    add_runner_arguments(parser)
    parser.add_argument(
        '--resume',
        nargs='?',
        const='auto',
        help='resume from CHECKPOINT, or without a value from the latest '
        'checkpoint in the work dir')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    cfg = load_runner_config(args)
    if args.resume == 'auto':
        cfg.resume, cfg.load_from = True, None
    elif args.resume:
        cfg.resume, cfg.load_from = True, args.resume
    # long single-process work runs before the process group starts: the
    # config's synthetic world, then its label set, on first use
    prepare_data_roots(cfg)
    prepare_label_set(cfg)
    Runner.from_cfg(cfg).train()
    finish_dist()


if __name__ == '__main__':
    main()
