"""Makes a label set (map JSON, no scores) from a data root's 2D labels.

    python tools/make_labels.py ipm --data DIR --split train
        [--mode flat|elevation] [--surface trajectory|plane]
        [--ground-height H] [--labels2d DIR] [--options KEY=VALUE ...]
        --out LABELS.json

``ipm``: weak labels by inverse perspective mapping (IPMLabeler; paper,
Sec. III-A). Only the 2D labels, calibration and poses are read: the GT
files of the data root are not needed. ``--options`` sets any other
IPMLabeler argument (e.g. ``prior_weight=0.2 accumulate=True``). The file
is written atomically; ``meta`` records the generator's settings, the data
root and split and the data root's own provenance. Finished scenes are
kept in ``LABELS.json.partial/`` until the end, so an interrupted run
resumes where it stopped (with the same settings). Label quality:

    python tools/eval_map.py LABELS.json DIR/gt/train.json --dims 3
"""
import argparse
import glob
import os.path as osp
import sys

from mmengine.config import DictAction

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.label_generators import write_label_set
from projects.maprf.registry import LABEL_GENERATORS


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
    ipm.add_argument('--ground-height', type=float, default=0.0,
                     help="the ground's z in the ego frame, metres (about "
                     '-0.33 for Argoverse 2)')
    ipm.add_argument('--labels2d', help="a folder of users' own 2D labels "
                     'to read instead of the info file\'s (docs/data.md)')
    ipm.add_argument('--options', nargs='+', action=DictAction, default={},
                     help='other IPMLabeler arguments, KEY=VALUE')
    ipm.add_argument('--out', required=True, help='the label set to write')
    ipm.add_argument('--quiet', action='store_true', help='no progress bar')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    cfg = dict(type='IPMLabeler', mode=args.mode, surface=args.surface,
               ground_height=args.ground_height)
    cfg.update(args.options)
    try:
        labeler = LABEL_GENERATORS.build(cfg)
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False,
                                 labels2d_dir=args.labels2d)
    except (TypeError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    finished = glob.glob(osp.join(args.out + '.partial', '*.scene.json'))
    if finished:
        print(f'resuming: {len(finished)} scenes done in {args.out}.partial')
    try:
        stats = write_label_set(labeler, dataset, args.out, args.split,
                                progress=not args.quiet)
    except (ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    seconds, fresh = stats['seconds'], stats['fresh']
    print(f'written: {args.out} ({stats["frames"]} frames, '
          f'{stats["elements"]} elements; {fresh} frames labelled in '
          f'{seconds:.1f} s, {seconds / max(fresh, 1):.3f} s per frame)')


if __name__ == '__main__':
    main()
