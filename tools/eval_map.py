"""Chamfer-distance AP of a prediction file against a GT file.

    python tools/eval_map.py PRED GT [--dims 2|3] [--thresholds 0.5 1.0 1.5]
                             [--distances [--min-score S]] [--out RESULT.json]

Both files are map JSON. Prints a per-class table and, with ``--out``,
writes ``{"mAP", "AP": {class: {threshold: ..}}, "class_AP", "counts",
"settings"}``. The protocol is MapTR's; see docs/evaluation.md.

``--distances`` adds how far the elements are, scores aside: each
element's Chamfer distance to the nearest GT element of its class (median,
shares within each threshold) and the shares of GT elements within each
threshold of an element (``"distances"`` in the result file): where AP
says a set is poor, this says whether its elements are off by decimetres
or metres, and how much of the map it misses. ``--min-score`` chooses the
elements first (a prediction file's scores; a label set has none).
"""
import argparse
import sys
import time

from projects.maprf.evaluation import (chamfer_ap, element_distances,
                                       format_ap_table, format_distance_table,
                                       load_gt)
from projects.maprf.structures import MapJSONError, load_map_json
from projects.maprf.utils import dump_json_atomic


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        description='Chamfer-distance AP of map predictions.')
    parser.add_argument('pred', help='predictions (map JSON, with scores)')
    parser.add_argument('gt', help='ground truth (map JSON)')
    parser.add_argument(
        '--dims',
        type=int,
        choices=[2, 3],
        help='2: BEV (x, y); 3: x, y, z (default: 3 if both files are 3-D, '
        'else 2)')
    parser.add_argument(
        '--thresholds',
        type=float,
        nargs='+',
        default=[0.5, 1.0, 1.5],
        help='Chamfer distance thresholds in metres')
    parser.add_argument('--distances', action='store_true',
                        help="also each element's distance to the nearest "
                        'GT element of its class, and the GT covered')
    parser.add_argument('--min-score', type=float, default=0.0,
                        help='--distances: only elements of at least this '
                        'score')
    parser.add_argument('--out', help='write the result here (JSON)')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        pred, gt = load_map_json(args.pred), load_gt(args.gt)
    except (MapJSONError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    dims = args.dims or min(pred.dims, gt.dims)
    for path, data in ((args.pred, pred), (args.gt, gt)):
        if dims > data.dims:
            sys.exit(f'error: --dims {dims} needs 3-D points, but {path} '
                     f'has {data.dims}-D points')
    start = time.perf_counter()
    try:
        result = chamfer_ap(pred.samples, gt.samples, gt.classes, dims,
                            args.thresholds)
    except ValueError as e:
        sys.exit(f'error: {e}')
    result.settings.update(pred_file=args.pred, gt_file=args.gt)
    space = 'BEV' if dims == 2 else '3D'
    print(format_ap_table(
        result, f'Chamfer AP ({space}) of {args.pred} against {args.gt}, '
        f'{len(gt.samples)} GT samples, {time.perf_counter() - start:.2f} s'))
    out = result.to_dict()
    if args.distances:
        distances = element_distances(pred.samples, gt.samples, gt.classes,
                                      dims, min_score=args.min_score)
        print(format_distance_table(
            distances, args.thresholds,
            f'\nChamfer distance ({space}, metres) to the nearest element '
            f'of the class, scores >= {args.min_score}'))
        out['distances'] = dict(distances.summary(args.thresholds),
                                settings=distances.settings)
    if args.out:
        dump_json_atomic(out, args.out, indent=1)
        print(f'written: {args.out}')
    return result


if __name__ == '__main__':
    main()
