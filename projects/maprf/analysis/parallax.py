"""How much the auxiliary frames of a self-training round can say about
where the map's lines are: for every GT segment of a frame, the angle
between its plane through one camera's centre at the frame and at the
frame t + offset (``segment_plane_angles``). 0 degrees: the 2D labels of
both frames give the same plane and leave the segment's depth in it free.
It reads the GT (``tools/parallax.py``).

Per class, over the segments inside the range (x within +-half_range[0],
y within +-half_range[1], ego frame, metres), weighted by their length:
the median angle and the shares below 1 and 3 degrees and above 10, for
each offset alone and for the best of them (what all the round's
auxiliary frames give together). An offset's frame is the one a round's
rays take (``frames_at_offsets``: the scene's frame nearest to t +
offset, within 0.25 s); frames without one are left out of that offset.
"""
from typing import Sequence

import numpy as np

from ..datasets import dataset_scenes, frames_at_offsets
from ..geometry import segment_plane_angles

__all__ = ['segment_parallax']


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


def segment_parallax(frames, gt, offsets: Sequence[float] = (-2.0, 2.0),
                     camera: str = 'CAM_FRONT', every: int = 4,
                     half_range: Sequence[float] = (30.0, 15.0)) -> dict:
    """The plane angles that auxiliary frames give the GT segments of a
    split (see the module's description).

    Args:
        frames (BaseMapDataset): the split (its infos: poses, cameras,
            timestamps).
        gt (MapJSON): the split's GT.
        offsets (Sequence[float]): auxiliary offsets, seconds.
        camera (str): the camera whose centres make the planes.
        every (int): every n-th frame.
        half_range (Sequence[float]): half extents in x and y, ego frame,
            metres.

    Returns:
        dict: per offset (``str``) and ``'best'``, per class name, the
        summary (``segments``, ``median`` degrees, ``below_1``,
        ``below_3``, ``above_10`` length shares), None where no segment.

    Raises:
        ValueError: a frame not in the GT, or without the camera (naming
            it).
    """
    neighbours = _offset_frames(frames, offsets)
    keys = [str(o) for o in offsets] + ['best']
    angles = {k: {c: [] for c in gt.classes} for k in keys}
    lengths = {k: {c: [] for c in gt.classes} for k in keys}
    for info in frames.data_list[::every]:
        token = info['token']
        if token not in gt.samples:
            raise ValueError(f'{token}: not in the GT file')
        centre = _camera_centre(info, camera, token)
        to_ego = np.linalg.inv(np.asarray(info['ego2global'], np.float64))
        others = {o: (to_ego @ np.asarray(n['ego2global'], np.float64)
                      @ np.append(_camera_centre(n, camera,
                                                 n['token']), 1.0))[:3]
                  for o, n in neighbours[token].items()}
        if not others:
            continue
        sample = gt.samples[token]
        for label, line in zip(sample.labels, sample.polylines):
            starts, ends = line[:-1, :3], line[1:, :3]
            middle = (starts + ends) / 2
            length = np.linalg.norm(ends - starts, axis=1)
            keep = ((length > 1e-3) & (np.abs(middle[:, 0]) <= half_range[0])
                    & (np.abs(middle[:, 1]) <= half_range[1]))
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
    return {k: {c: _summary(np.concatenate(angles[k][c] or [[]]),
                            np.concatenate(lengths[k][c] or [[]]))
                for c in gt.classes} for k in keys}
