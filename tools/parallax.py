"""How much the auxiliary frames of a self-training round can say about
where the map's lines are: for every GT segment of a frame, the angle
between its plane through one camera's centre at the frame and at the
frame t + offset (``segment_plane_angles``). 0 degrees: the 2D labels of
both frames give the same plane and leave the segment's depth in it free.
An analysis: it reads the GT (``projects/maprf/analysis/parallax.py``
computes the figures).

    python tools/parallax.py --data DIR [--split train] [--offsets -2 2]
        [--camera CAM_FRONT] [--every 4] [--range 30 15] [--out FILE.json]

Per class, over the segments inside the range (x within +-range[0], y
within +-range[1], ego frame, metres), weighted by their length: the
median angle and the shares below 1 and 3 degrees and above 10, for each
offset alone and for the best of them (what all the round's auxiliary
frames give together). An offset's frame is the one a round's rays
take (``frames_at_offsets``: the scene's frame nearest to t + offset,
within 0.25 s); frames without one are left out of that offset.
"""
import argparse
import sys

from projects.maprf.analysis import segment_parallax
from projects.maprf.datasets import BaseMapDataset
from projects.maprf.evaluation import load_gt
from projects.maprf.structures import MapJSONError
from projects.maprf.utils import dump_json_atomic


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--data', required=True, help='a data root')
    parser.add_argument('--split', default='train')
    parser.add_argument('--offsets', type=float, nargs='+',
                        default=[-2.0, 2.0], help='seconds')
    parser.add_argument('--camera', default='CAM_FRONT')
    parser.add_argument('--every', type=int, default=4,
                        help='every n-th frame')
    parser.add_argument('--range', type=float, nargs=2, default=[30.0, 15.0],
                        help='half extents in x and y, metres')
    parser.add_argument('--out', help='write the figures here (JSON)')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        frames = BaseMapDataset(args.data, f'infos/{args.split}.json',
                                load_images=False, load_labels2d=False)
        gt = load_gt(f'{args.data}/gt/{args.split}.json')
        figures = segment_parallax(frames, gt, args.offsets, args.camera,
                                   args.every, args.range)
    except (MapJSONError, FileNotFoundError, ValueError) as e:
        sys.exit(f'error: {e}')
    keys = [str(o) for o in args.offsets] + ['best']
    print(f'plane angle between the {args.camera} at t and at t + offset, '
          f'GT segments of every {args.every}th {args.split} frame, '
          'length-weighted (degrees)')
    print('offset | class | segments | median | < 1 | < 3 | > 10')
    for k in keys:
        for c, s in figures[k].items():
            if s is not None:
                print(f"{k} | {c} | {s['segments']} | {s['median']:.2f} | "
                      f"{100 * s['below_1']:.0f}% | {100 * s['below_3']:.0f}%"
                      f" | {100 * s['above_10']:.0f}%")
    if args.out:
        dump_json_atomic(dict(figures=figures, settings=vars(args)), args.out,
                         indent=1)
        print(f'written: {args.out}')
    return figures


if __name__ == '__main__':
    main()
