"""Creates MapRF datasets (info files, images, 2D labels, GT files).

    python tools/create_data.py synthetic --out DIR [--scenes N]
        [--val-scenes K] [--frames F] [--seed S]
        [--terrain hilly|flat|mixed] [--rig nuscenes|av2|RIG.json]
        [--image-scale X]
    python tools/create_data.py av2-replay --log LOGDIR [--log ...]
        --out DIR [--val-logs K] [--rig nuscenes|av2|RIG.json]

Both write ``DIR/infos/{train,val}.json`` and the GT files
``DIR/gt/{train,val}.json``, with a progress bar, and resume where an
interrupted run stopped. See docs/data.md.
"""
import argparse
import sys

from projects.maprf.datasets.synthetic import WorldSettings, create_synthetic


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Create MapRF datasets.')
    sub = parser.add_subparsers(dest='kind', required=True)
    syn = sub.add_parser('synthetic', help='the embedded synthetic world')
    syn.add_argument('--out', required=True, help='data root to write')
    syn.add_argument('--scenes', type=int, default=40,
                     help='training scenes')
    syn.add_argument('--val-scenes', type=int, default=8,
                     help='validation scenes')
    syn.add_argument('--frames', type=int, default=40,
                     help='frames per scene (20 to 100)')
    syn.add_argument('--seed', type=int, default=0)
    syn.add_argument('--terrain', choices=['hilly', 'flat', 'mixed'],
                     default='hilly')
    syn.add_argument('--rig', default='nuscenes',
                     help="'nuscenes', 'av2' or a rig JSON file")
    syn.add_argument('--image-scale', type=float, default=0.07,
                     help='image size relative to the rig (0.07: 112 x 63)')
    replay = sub.add_parser(
        'av2-replay', help='render Argoverse 2 logs (real map, ground '
        'height and poses)')
    replay.add_argument('--log', action='append', required=True,
                        help='an Argoverse 2 log folder (repeatable)')
    replay.add_argument('--out', required=True, help='data root to write')
    replay.add_argument('--val-logs', type=int, default=0,
                        help='the last K logs form the val split (default '
                        '0: the val split is empty)')
    replay.add_argument('--rig', default='av2',
                        help='rig of logs without calibration')
    replay.add_argument('--image-scale', type=float, default=0.055)
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    if args.kind == 'synthetic':
        try:
            settings = WorldSettings(terrain=args.terrain, rig=args.rig,
                                     image_scale=args.image_scale,
                                     frames=args.frames)
            create_synthetic(args.out, settings,
                             dict(train=args.scenes, val=args.val_scenes),
                             args.seed)
        except (ValueError, FileNotFoundError) as e:
            sys.exit(f'error: {e}')
    else:
        from projects.maprf.datasets.synthetic.av2_replay import create_replay
        try:
            create_replay(args.out, args.log, args.val_logs,
                          WorldSettings(rig=args.rig,
                                        image_scale=args.image_scale))
        except (ValueError, FileNotFoundError, ImportError) as e:
            sys.exit(f'error: {e}')
    print(f'done: {args.out}')


if __name__ == '__main__':
    main()
