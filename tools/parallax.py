"""How much the auxiliary frames of a self-training round can say about
where the map's lines are: for every GT segment of a frame, the angle
between its plane through one camera's centre at the frame and at the
frame t + offset (``segment_plane_angles``). 0 degrees: the 2D labels of
both frames give the same plane and leave the segment's depth in it free.
An analysis: it reads the GT.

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

import numpy as np

from projects.maprf.datasets import (BaseMapDataset, dataset_scenes,
                                     frames_at_offsets)
from projects.maprf.geometry import segment_plane_angles
from projects.maprf.structures import MapJSONError, load_map_json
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


def _camera_centre(info, camera, where):
    for cam in info['cams']:
        if cam['name'] == camera:
            return np.asarray(cam['cam2ego'], np.float64)[:3, 3]
    raise ValueError(f"{where}: no camera {camera!r} (the frame has "
                     f"{[c['name'] for c in info['cams']]})")


def _offset_frames(frames, offsets):
    """token -> {offset: info of its frame at t + offset} (as a round's
    rays find them, :func:`frames_at_offsets`)."""
    out = {}
    for scene in dataset_scenes(frames):
        times = np.array([info['timestamp'] for info in scene.infos])
        found = frames_at_offsets(times, offsets)
        for info, row in zip(scene.infos, found):
            out[info['token']] = {o: scene.infos[a]
                                  for o, a in zip(offsets, row) if a >= 0}
    return out


def _summary(angles, lengths):
    if not len(angles):
        return None
    order = np.argsort(angles)
    weight = np.cumsum(lengths[order]) / lengths.sum()
    return dict(segments=int(len(angles)),
                median=float(angles[order][np.searchsorted(weight, 0.5)]),
                below_1=float(lengths[angles < 1].sum() / lengths.sum()),
                below_3=float(lengths[angles < 3].sum() / lengths.sum()),
                above_10=float(lengths[angles > 10].sum() / lengths.sum()))


def main(argv=None):
    args = parse_args(argv)
    try:
        frames = BaseMapDataset(args.data, f'infos/{args.split}.json',
                                load_images=False, load_labels2d=False)
        gt = load_map_json(f'{args.data}/gt/{args.split}.json')
    except (MapJSONError, FileNotFoundError, ValueError) as e:
        sys.exit(f'error: {e}')
    infos = frames.data_list
    neighbours = _offset_frames(frames, args.offsets)
    keys = [str(o) for o in args.offsets] + ['best']
    angles = {k: {c: [] for c in gt.classes} for k in keys}
    lengths = {k: {c: [] for c in gt.classes} for k in keys}
    for info in infos[::args.every]:
        token = info['token']
        if token not in gt.samples:
            sys.exit(f'error: {token} is not in {args.data}/gt/'
                     f'{args.split}.json')
        centre = _camera_centre(info, args.camera, token)
        to_ego = np.linalg.inv(np.asarray(info['ego2global'], np.float64))
        others = {o: (to_ego @ np.asarray(n['ego2global'], np.float64)
                      @ np.append(_camera_centre(n, args.camera,
                                                 n['token']), 1.0))[:3]
                  for o, n in neighbours[token].items()}
        if not others:
            continue
        sample = gt.samples[token]
        for label, line in zip(sample.labels, sample.polylines):
            starts, ends = line[:-1, :3], line[1:, :3]
            middle = (starts + ends) / 2
            length = np.linalg.norm(ends - starts, axis=1)
            keep = ((length > 1e-3) & (np.abs(middle[:, 0]) <= args.range[0])
                    & (np.abs(middle[:, 1]) <= args.range[1]))
            if not keep.any():
                continue
            name = gt.classes[label]
            each = {o: segment_plane_angles(starts[keep], ends[keep], centre,
                                            c) for o, c in others.items()}
            for o, a in each.items():
                angles[str(o)][name].append(a)
                lengths[str(o)][name].append(length[keep])
            angles['best'][name].append(np.max(list(each.values()), axis=0))
            lengths['best'][name].append(length[keep])
    figures = {k: {c: _summary(np.concatenate(angles[k][c] or [[]]),
                               np.concatenate(lengths[k][c] or [[]]))
                   for c in gt.classes} for k in keys}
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
