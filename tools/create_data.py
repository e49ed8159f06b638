"""Creates MapRF datasets (info files, images, 2D labels, GT files).

    python tools/create_data.py config CONFIG [--cfg-options KEY=VALUE ...]
    python tools/create_data.py synthetic --out DIR [--scenes N]
        [--val-scenes K] [--frames F] [--seed S] [--workers N]
        [--terrain hilly|flat|mixed] [--rig nuscenes|av2|RIG.json]
        [--image-scale X] [--label-scale L] [--annotator-distance D]
    python tools/create_data.py av2-replay --log LOGDIR [--log ...]
        --out DIR [--val-logs K] [--rig nuscenes|av2|RIG.json]
        [--image-scale X] [--label-scale L] [--annotator-distance D]
        [--layout maprf|av2] [--av2-split val]
    python tools/create_data.py av2 --root ROOT --out DIR [--split S ...]
        [--split-file F] [--no-images] [--pc-range X0 Y0 Z0 X1 Y1 Z1]
        [--image-scale X] [--label-scale L] [--annotator-distance D]
        [--undistort] [--frames-from lidar|poses] [--frame-stride N]
        [--max-frames M] [--occlusion-width W]
    python tools/create_data.py nuscenes --root ROOT
        --version v1.0-trainval|v1.0-mini --out DIR [--split S ...]
        [--split-file F] [--no-images] [--pc-range X0 Y0 Z0 X1 Y1 Z1]
        [--image-scale X] [--label-scale L] [--annotator-distance D]
        [--lidar-sweeps N]

``config``: the data roots a config's loaders need, with the config's
settings (its synthetic world; what ``tools/train.py`` makes on first
use). All but ``av2-replay --layout av2`` write ``DIR/infos/{train,val}.json``
and the GT files ``DIR/gt/{train,val}.json``, with a progress bar, and
resume where an interrupted run stopped (``av2``: per log, ``nuscenes``:
per scene). ``av2-replay --layout av2`` writes the rendered logs as an
Argoverse 2 sensor dataset, ``DIR/<av2-split>/<log id>/``, for
``create_data.py av2 --root DIR``. See docs/data.md and docs/datasets.md.
"""
import argparse
import sys

from mmengine.config import Config, DictAction

from projects.maprf.data_preparation import prepare_data_roots
from projects.maprf.data_preparation.av2 import (AV2Settings, convert_av2,
                                                 create_replay,
                                                 write_replay_log)
from projects.maprf.data_preparation.nuscenes import (NuScenesSettings,
                                                      convert_nuscenes)
from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                       create_synthetic)
from projects.maprf.utils import scene_workers


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Create MapRF datasets.')
    sub = parser.add_subparsers(dest='kind', required=True)
    config = sub.add_parser('config', help="the data roots a config's "
                            'loaders need (its synthetic world)')
    config.add_argument('config', help='a training or test config')
    config.add_argument('--cfg-options', nargs='+', action=DictAction,
                        default={}, help='override config settings')
    syn = sub.add_parser('synthetic', help='the embedded synthetic world')
    syn.add_argument('--out', required=True, help='data root to write')
    syn.add_argument('--scenes', type=int, default=40,
                     help='training scenes')
    syn.add_argument('--val-scenes', type=int, default=8,
                     help='validation scenes')
    syn.add_argument('--frames', type=int, default=40,
                     help='frames per scene (20 to 100)')
    syn.add_argument('--seed', type=int, default=0)
    syn.add_argument('--workers', type=int,
                     help='processes that share the scenes (default: one '
                     'per core, at most 8)')
    syn.add_argument('--terrain', choices=['hilly', 'flat', 'mixed'],
                     default='hilly')
    syn.add_argument('--rig', default='nuscenes',
                     help="'nuscenes', 'av2' or a rig JSON file")
    syn.add_argument('--image-scale', type=float, default=0.07,
                     help='image size relative to the rig (0.07: 112 x 63)')
    _add_label_arguments(syn, 3.0, 'relative to the images (3: 336 x 189)')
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
    _add_label_arguments(replay, 3.0, 'relative to the images')
    replay.add_argument('--layout', choices=['maprf', 'av2'],
                        default='maprf',
                        help='maprf: a MapRF data root (images, 2D labels, '
                        'GT); av2: an Argoverse 2 sensor dataset of the '
                        'rendered logs (OUT/<av2-split>/<log id>/) for '
                        "'create_data.py av2'")
    replay.add_argument('--av2-split', default='val',
                        help='--layout av2: the split folder')
    _add_av2_parser(sub)
    _add_nuscenes_parser(sub)
    return parser.parse_args(argv)


def _add_label_arguments(parser, default_scale, relative_to):
    parser.add_argument('--label-scale', type=float, default=default_scale,
                        help=f'2D label size {relative_to}')
    parser.add_argument('--annotator-distance', type=float, default=60.0,
                        help='the 2D labels show every map element within '
                        'this distance of the camera, metres')


def _add_av2_parser(sub):
    av2 = sub.add_parser(
        'av2', help='convert the Argoverse 2 sensor dataset '
        '(ROOT/{train,val,test}/<log_id>/)')
    av2.add_argument('--root', required=True,
                     help='the Argoverse 2 sensor dataset folder')
    av2.add_argument('--out', required=True, help='data root to write')
    av2.add_argument('--split', action='append',
                     help='convert only this split (repeatable; default '
                     'all)')
    av2.add_argument('--split-file',
                     help='JSON mapping log ids to splits (e.g. a '
                     'geographically disjoint split); default: the '
                     'folders train/val/test')
    av2.add_argument('--no-images', action='store_true',
                     help='no camera images needed or written; the info '
                     'files name where they would be')
    av2.add_argument('--pc-range', type=float, nargs=6,
                     default=[-30.0, -15.0, -5.0, 30.0, 15.0, 3.0],
                     metavar=('X0', 'Y0', 'Z0', 'X1', 'Y1', 'Z1'),
                     help='perception range, ego frame, metres')
    av2.add_argument('--image-scale', type=float, default=1.0,
                     help='image size relative to the cameras (1: 2048 x '
                     '1550, images linked)')
    _add_label_arguments(av2, 1.0, 'relative to the cameras (1: 2048 x '
                         '1550, whatever the image scale; 3 for a replay '
                         "written by 'av2-replay --layout av2')")
    av2.add_argument('--label-width', type=int, default=2,
                     help='2D label line width, label pixels')
    av2.add_argument('--undistort', action='store_true',
                     help='remove the lens distortion from the images')
    av2.add_argument('--frames-from', choices=['lidar', 'poses'],
                     default='lidar',
                     help="frames at the LiDAR sweeps (MapTRv2) or the "
                     "poses at 10 Hz (logs without sweeps)")
    av2.add_argument('--frame-stride', type=int, default=1,
                     help='keep every n-th frame')
    av2.add_argument('--max-frames', type=int,
                     help='at most this many frames per log')
    av2.add_argument('--occlusion-width', type=int, default=128,
                     help='labels hidden by the ground (a crest) are found '
                     'by ray casting the ground raster on this many pixels '
                     'along each camera\'s longer side; 0: no occlusion')


def _convert_av2(args):
    settings = AV2Settings(
        pc_range=tuple(args.pc_range), image_scale=args.image_scale,
        label_width=args.label_width, images=not args.no_images,
        undistort=args.undistort, frames_from=args.frames_from,
        frame_stride=args.frame_stride, max_frames=args.max_frames,
        label_scale=args.label_scale, occlusion_width=args.occlusion_width,
        annotator_distance=args.annotator_distance)
    summary = convert_av2(args.root, args.out, settings, args.split_file,
                          args.split)
    for split, counts in summary.items():
        print(f'{split}: {counts["logs"]} logs, {counts["frames"]} frames '
              f'({counts["discarded"]} discarded: cameras out of sync)')


def _add_nuscenes_parser(sub):
    nusc = sub.add_parser(
        'nuscenes', help='convert nuScenes (ROOT/<version>/*.json, '
        'ROOT/samples, ROOT/sweeps, ROOT/maps/expansion)')
    nusc.add_argument('--root', required=True,
                      help='the nuScenes dataset folder')
    nusc.add_argument('--version', default='v1.0-trainval',
                      choices=['v1.0-trainval', 'v1.0-mini', 'v1.0-test'])
    nusc.add_argument('--out', required=True, help='data root to write')
    nusc.add_argument('--split', action='append',
                      help='convert only this split (repeatable; default '
                      'all)')
    nusc.add_argument('--split-file',
                      help='JSON mapping scene names to splits (e.g. the '
                      'geographically disjoint split of Lilja et al.); '
                      "default: the devkit's split")
    nusc.add_argument('--no-images', action='store_true',
                      help='no camera images needed or written; the info '
                      'files name where they would be')
    nusc.add_argument('--pc-range', type=float, nargs=6,
                      default=[-30.0, -15.0, -5.0, 30.0, 15.0, 3.0],
                      metavar=('X0', 'Y0', 'Z0', 'X1', 'Y1', 'Z1'),
                      help='perception range, ego frame (x forward), '
                      'metres')
    nusc.add_argument('--image-scale', type=float, default=1.0,
                      help='image size relative to the cameras (1: 1600 x '
                      '900, images linked)')
    _add_label_arguments(nusc, 1.0, 'relative to the cameras (1: 1600 x '
                         '900, whatever the image scale)')
    nusc.add_argument('--label-width', type=int, default=2,
                      help='2D label line width, label pixels')
    nusc.add_argument('--lidar-sweeps', type=int, default=5,
                      help='LiDAR sweeps per frame for the vertex heights')


def _convert_nuscenes(args):
    settings = NuScenesSettings(
        pc_range=tuple(args.pc_range), image_scale=args.image_scale,
        label_width=args.label_width, images=not args.no_images,
        lidar_sweeps=args.lidar_sweeps, label_scale=args.label_scale,
        annotator_distance=args.annotator_distance)
    summary = convert_nuscenes(args.root, args.version, args.out, settings,
                               args.split_file, args.split)
    for split, counts in summary.items():
        heights = ', '.join(f'{k} {v}'
                            for k, v in counts['height_sources'].items())
        print(f'{split}: {counts["scenes"]} scenes, {counts["frames"]} '
              f'frames ({counts["missing"]} listed scenes not in '
              f'{args.version}); vertex heights: {heights}')


def main(argv=None):
    args = parse_args(argv)
    if args.kind == 'config':
        try:
            cfg = Config.fromfile(args.config)
            cfg.merge_from_dict(args.cfg_options)
            made = prepare_data_roots(cfg)
        except (ValueError, FileNotFoundError) as e:
            sys.exit(f'error: {e}')
        print(f'done: {", ".join(made) or "every data root was made already"}')
        return
    if args.kind == 'synthetic':
        try:
            settings = WorldSettings(
                terrain=args.terrain, rig=args.rig,
                image_scale=args.image_scale, frames=args.frames,
                label_scale=args.label_scale,
                annotator_distance=args.annotator_distance)
            create_synthetic(args.out, settings,
                             dict(train=args.scenes, val=args.val_scenes),
                             args.seed, workers=scene_workers(args.workers))
        except (ValueError, FileNotFoundError) as e:
            sys.exit(f'error: {e}')
    elif args.kind == 'av2':
        try:
            _convert_av2(args)
        except (ValueError, FileNotFoundError, ImportError, OSError) as e:
            sys.exit(f'error: {e}')
    elif args.kind == 'nuscenes':
        try:
            _convert_nuscenes(args)
        except (ValueError, FileNotFoundError, ImportError, OSError) as e:
            sys.exit(f'error: {e}')
    else:
        try:
            _replay(args)
        except (ValueError, FileNotFoundError, ImportError, OSError) as e:
            sys.exit(f'error: {e}')
    print(f'done: {args.out}')


def _replay(args):
    settings = WorldSettings(rig=args.rig, image_scale=args.image_scale,
                             label_scale=args.label_scale,
                             annotator_distance=args.annotator_distance)
    if args.layout == 'maprf':
        create_replay(args.out, args.log, args.val_logs, settings)
        return
    for seed, log in enumerate(args.log):  # the seeds of the maprf layout
        folder = write_replay_log(log, args.out, args.av2_split, settings,
                                  seed)
        print(f'written: {folder}')
    print('convert it with the replay\'s 2D labels: python '
          f'tools/create_data.py av2 --root {args.out} --out DIR '
          f'--label-scale {args.label_scale:g} --label-width '
          f'{settings.label_width}')


if __name__ == '__main__':
    main()
