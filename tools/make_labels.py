"""Makes a label set (map JSON, no scores) from a data root's 2D labels.

    python tools/make_labels.py ipm --data DIR --split train
        [--mode flat|elevation] [--surface trajectory|plane]
        [--ground-height H] [--labels2d DIR]
        [--labels2d-noise KEY=VALUE ...] [--options KEY=VALUE ...]
        [--workers N] --out LABELS.json
    python tools/make_labels.py nerf --config MAP_CONFIG
        --checkpoint MAP_CKPT --out LABELS.json [--matcher NAME]
        [--previous-labels LABELS0.json] [--aux-offsets -2 2]
        [--self-training FILE] [--round R] [--device cpu]
        [--cfg-options KEY=VALUE ...]

``ipm``: weak labels by inverse perspective mapping (IPMLabeler; paper,
Sec. III-A). Only the 2D labels, calibration and poses are read: the GT
files of the data root are not needed. ``--options`` sets any other
IPMLabeler argument (e.g. ``prior_weight=0.2 accumulate=True``);
``--labels2d-noise`` makes the 2D labels noisy on load (``jitter=1.5
drop=0.1 flip=0.05 split=0.1 seed=0``, docs/data.md); ``--workers``
processes share the scenes (default: one per core). The file
is written atomically; ``meta`` records the generator's settings, the data
root and split and the data root's own provenance. Finished scenes are
kept in ``LABELS.json.partial/`` until the end, so an interrupted run
resumes where it stopped (with the same settings). Label quality:

    python tools/eval_map.py LABELS.json DIR/gt/train.json --dims 3

``nerf``: NeRF pseudo labels, one self-training round outside the runner
(:class:`SelfTrainingRound`): the map model of MAP_CONFIG with MAP_CKPT
predicts the training split of MAP_CONFIG's training dataset, the matcher
keeps the predictions that condition the MC-NeRF (a matcher that compares
them with the label set the model was trained on, HierarchicalMatcher,
reads ``--previous-labels``, which must be a weak label set; so does the
MultiViewLabeler, which needs its instance ids), the MC-NeRF is trained
over the split, and NeRFLabeler writes the pseudo labels. The
components come from MAP_CONFIG's ``self_training`` section, or, where it
has none, from ``--self-training`` (default
``configs/_base_/self_training/mc_nerf_cpu.py``); ``--cfg-options``
applies last. Each stage's output is kept in ``LABELS.json.round/`` and
reused by a run with the same settings; the 3D GT is never read. Started
as several processes at once (``RANK`` / ``WORLD_SIZE``, e.g. by torchrun,
or Slurm's variables), rank 0 runs the first stages and every process
labels its share of the scenes; a single process shares the match and
label stages with the config's ``scene_workers`` forked processes (one
per core by default; ``--cfg-options scene_workers=1`` keeps them in
it). See docs/self_training.md.
"""
import argparse
import glob
import json
import os.path as osp
import sys

from mmengine.config import Config, DictAction
from mmengine.registry import init_default_scope

from projects.maprf.data_preparation import prepare_data_roots
from projects.maprf.datasets import BaseMapDataset
from projects.maprf.label_generators import write_label_set
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.self_training import SelfTrainingRound, with_self_training
from projects.maprf.utils import (ThreadGovernor, process_rank,
                                  scene_workers)

SELF_TRAINING = osp.normpath(osp.join(
    osp.dirname(osp.abspath(__file__)), '..', 'configs', '_base_',
    'self_training', 'mc_nerf_cpu.py'))


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='generator', required=True)
    ipm = sub.add_parser('ipm', help='IPM weak labels (IPMLabeler)')
    ipm.add_argument('--data', required=True, help='a MapRF data root')
    ipm.add_argument('--split', default='train')
    ipm.add_argument('--mode', choices=['flat', 'elevation'],
                     default='elevation')
    ipm.add_argument('--surface', choices=['trajectory', 'plane'],
                     default='trajectory',
                     help="what an instance's elevation raises (elevation "
                     'mode): the drive\'s ground from the poses, or the '
                     'ground plane')
    ipm.add_argument('--ground-height', type=float,
                     help="the ground's z in the ego frame, metres (default: "
                     "minus the data root's recorded ego_height, 0 if none)")
    ipm.add_argument('--labels2d', help="a folder of users' own 2D labels "
                     'to read instead of the info file\'s (docs/data.md)')
    ipm.add_argument('--labels2d-noise', nargs='+', action=DictAction,
                     default={}, help='2D-label noise on load, KEY=VALUE '
                     '(jitter, drop, flip, split, seed)')
    ipm.add_argument('--options', nargs='+', action=DictAction, default={},
                     help='other IPMLabeler arguments, KEY=VALUE')
    ipm.add_argument('--workers', type=int,
                     help='processes that share the scenes (default: one '
                     'per core, at most 8)')
    ipm.add_argument('--out', required=True, help='the label set to write')
    ipm.add_argument('--quiet', action='store_true', help='no progress bar')
    nerf = sub.add_parser('nerf', help='NeRF pseudo labels: one '
                          'self-training round (SelfTrainingRound)')
    nerf.add_argument('--config', required=True, help='the map model config')
    nerf.add_argument('--checkpoint', required=True,
                      help="the map model's weights (the previous round)")
    nerf.add_argument('--out', required=True, help='the label set to write')
    nerf.add_argument('--matcher', help='a MATCHERS type, e.g. '
                      'MapToRayMatcher, HierarchicalMatcher, '
                      'ConfidenceNMSMatcher (its default settings)')
    nerf.add_argument('--previous-labels',
                      help='the label set the map model was trained on, for '
                      'a matcher or labeler that reads it (HierarchicalMatcher'
                      ', MultiViewLabeler)')
    nerf.add_argument('--aux-offsets', type=float, nargs='*',
                      help='auxiliary frame offsets, seconds (none: no '
                      'auxiliary frames)')
    nerf.add_argument('--self-training', default=SELF_TRAINING,
                      help='the self_training section used where the '
                      'config has none')
    nerf.add_argument('--round', type=int, default=1,
                      help="the round's number (provenance)")
    nerf.add_argument('--device', default='cpu')
    nerf.add_argument('--cfg-options', nargs='+', action=DictAction,
                      default={}, help='override config settings, e.g. '
                      'self_training.nerf_train.epochs=2')
    nerf.add_argument('--quiet', action='store_true',
                      help='no progress bars')
    return parser.parse_args(argv)


def round_config(args) -> Config:
    """MAP_CONFIG with its self_training section (see the module's
    description) and the command line's settings."""
    cfg = with_self_training(Config.fromfile(args.config),
                             args.self_training)
    if args.matcher:
        cfg.self_training.matcher = dict(type=args.matcher)
    if args.aux_offsets is not None:
        cfg.merge_from_dict({'self_training.rays.aux_offsets':
                             list(args.aux_offsets)})
    cfg.merge_from_dict(args.cfg_options)
    return cfg


def main_nerf(args):
    try:
        cfg = round_config(args)
        init_default_scope(cfg.get('default_scope', 'maprf'))
        prepare_data_roots(cfg)
        rank, world_size = process_rank()
        report = SelfTrainingRound(
            cfg, args.checkpoint, args.out,
            previous_labels=args.previous_labels, round_index=args.round,
            device=args.device, progress=not args.quiet, rank=rank,
            world_size=world_size, governor=ThreadGovernor()).run()
    except (TypeError, KeyError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    print(json.dumps(report))
    print(f'written: {args.out} (stage outputs in {args.out}.round/)')


def main(argv=None):
    args = parse_args(argv)
    if args.generator == 'nerf':
        return main_nerf(args)
    cfg = dict(type='IPMLabeler', mode=args.mode, surface=args.surface,
               ground_height=args.ground_height)
    cfg.update(args.options)
    try:
        labeler = LABEL_GENERATORS.build(cfg)
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False,
                                 labels2d_dir=args.labels2d,
                                 labels2d_noise=args.labels2d_noise)
    except (TypeError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    finished = glob.glob(osp.join(args.out + '.partial', '*.scene.json'))
    if finished:
        print(f'resuming: {len(finished)} scenes done in {args.out}.partial')
    try:
        stats = write_label_set(labeler, dataset, args.out, args.split,
                                progress=not args.quiet,
                                governor=ThreadGovernor(),
                                workers=scene_workers(args.workers))
    except (ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    seconds, fresh = stats['seconds'], stats['fresh']
    print(f'written: {args.out} ({stats["frames"]} frames, '
          f'{stats["elements"]} elements; {fresh} frames labelled in '
          f'{seconds:.1f} s, {seconds / max(fresh, 1):.3f} s per frame)')


if __name__ == '__main__':
    main()
