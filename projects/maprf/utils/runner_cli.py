"""Command-line options shared by the runner tools (train, test)."""
import os
import os.path as osp

from mmengine.config import Config, DictAction

from ..compat import adapt_cfg_to_device

__all__ = ['add_runner_arguments', 'load_runner_config']


def add_runner_arguments(parser):
    """Adds ``config``, ``--work-dir``, ``--cfg-options``, ``--launcher``
    and ``--local-rank`` to an ``argparse`` parser.

    Args:
        parser (argparse.ArgumentParser): the tool's parser.
    """
    parser.add_argument('config', help='config file')
    parser.add_argument(
        '--work-dir',
        help='where logs and checkpoints go (default: '
        'work_dirs/<config name>)')
    parser.add_argument(
        '--cfg-options',
        nargs='+',
        action=DictAction,
        help='override config settings, e.g. train_cfg.max_epochs=4')
    parser.add_argument(
        '--launcher',
        choices=['none', 'pytorch', 'slurm'],
        default='none',
        help='job launcher (pytorch: torchrun, see tools/dist_train.sh)')
    parser.add_argument('--local_rank', '--local-rank', type=int, default=0)


def load_runner_config(args) -> Config:
    """The config named by parsed runner arguments, with ``--cfg-options``,
    the launcher and the work dir applied, made ready for this machine's
    device (see :func:`projects.maprf.compat.adapt_cfg_to_device`).

    Args:
        args (argparse.Namespace): parsed with :func:`add_runner_arguments`.

    Returns:
        Config
    """
    os.environ.setdefault('LOCAL_RANK', str(args.local_rank))
    cfg = Config.fromfile(args.config)
    if args.cfg_options:
        cfg.merge_from_dict(args.cfg_options)
    cfg.launcher = args.launcher
    if args.work_dir:
        cfg.work_dir = args.work_dir
    elif cfg.get('work_dir') is None:
        cfg.work_dir = osp.join('work_dirs',
                                osp.splitext(osp.basename(args.config))[0])
    return adapt_cfg_to_device(cfg)
