"""A drive through a log map's lanes, for maps that come without ego poses:
the route is the first chain of lane segments along their successors
that reaches the length asked for (else the longest found; start lanes in
id order, depth first, at most 100 000 chains tried), driven along its
centre line at a steady speed by the synthetic world's trajectory model
(:func:`..synthetic.trajectory.poses_along`: x along the route, pitch and
roll from the ground under the wheels, as the real poses have them), the
ego origin raised ``ego_height`` along its z axis.

Real Argoverse 2 logs drive 2.5 and 4.7 m/s over 16 s (the two fixture
logs), their ego origin 0.32 m above the ground raster; the defaults drive
5 m/s for 16 s at that height.
"""
from typing import Callable, Dict, List, Tuple

import numpy as np

from ..synthetic.trajectory import WHEELBASE, poses_along

__all__ = ['lane_route', 'drive_poses']

#: The ego origin's height above the ground (the fixture logs' 0.318 and
#: 0.324, :func:`.log_reader.ego_height`), metres.
EGO_HEIGHT = 0.32
#: Route metres the drive cannot use (the synthetic trajectory's stop
#: before the end: the wheelbase and a metre).
_END = WHEELBASE + 1.0
#: Lanes chained at most, per route, and routes tried at most.
_MAX_LANES = 40
_MAX_TRIES = 100000


def _centrelines(avm) -> Dict[int, np.ndarray]:
    return {i: np.asarray(avm.get_lane_segment_centerline(i), np.float64)
            for i in sorted(avm.vector_lane_segments)}


def _lengths(lines: Dict[int, np.ndarray]) -> Dict[int, float]:
    return {i: float(np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1).sum())
            for i, p in lines.items()}


def lane_route(avm, length: float) -> List[int]:
    """The lane segments of a drive along successors of at least
    ``length`` metres (the first found, depth first from the smallest lane
    id), or of the longest drive found.

    Args:
        avm (ArgoverseStaticMap): the log's map.
        length (float): metres wanted.

    Returns:
        list[int]: lane segment ids in driving order (each lane once).
    """
    return _route(avm, _centrelines(avm), length)


def _route(avm, lines, length):
    """:func:`lane_route` on the map's centre lines, already read."""
    lengths = _lengths(lines)
    successors = {i: sorted(s for s in avm.vector_lane_segments[i].successors
                            if s in lines) for i in lines}
    best, best_length, tries = [], -1.0, 0

    def extend(route, total):
        nonlocal best, best_length, tries
        tries += 1
        if total > best_length:
            best, best_length = list(route), total
        if (total >= length or len(route) >= _MAX_LANES
                or tries >= _MAX_TRIES):
            return
        for nxt in successors[route[-1]]:
            if nxt not in route:
                route.append(nxt)
                extend(route, total + lengths[nxt])
                route.pop()
                if best_length >= length:
                    return

    for start in lines:
        extend([start], lengths[start])
        if best_length >= length or tries >= _MAX_TRIES:
            break
    return best


def drive_poses(avm, ground: Callable, speed: float = 5.0,
                duration: float = 16.0, rate: float = 10.0,
                ego_height: float = EGO_HEIGHT
                ) -> Tuple[np.ndarray, np.ndarray]:
    """Ego poses driving through the map's lanes.

    Args:
        avm (ArgoverseStaticMap): the log's map.
        ground (callable): ``ground(x, y)`` -> z, city frame, metres
            (:func:`.log_reader.read_ground_height`).
        speed (float): metres per second.
        duration (float): seconds wanted; less where the longest route is
            shorter.
        rate (float): poses per second.
        ego_height (float): the ego origin above the ground, metres.

    Returns:
        tuple: ``timestamps`` (T,) int64 nanoseconds from 0 and
        ``ego2global`` (T, 4, 4) ego to city transforms, metres.

    Raises:
        ValueError: a map whose longest lane route gives under 10 m of
            driving.
    """
    lines = _centrelines(avm)
    route = _route(avm, lines, speed * duration + _END)
    xy = np.concatenate([lines[i][:, :2] for i in route])
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    xy = xy[np.concatenate([[True], step > 1e-6])]  # shared end points
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(
        np.diff(xy, axis=0), axis=1))])
    if s[-1] < 10.0 + _END:
        raise ValueError(f'the map\'s longest lane route is {s[-1]:.1f} m, '
                         'too short to drive')
    times = np.arange(int(min(duration, (s[-1] - _END) / speed) * rate))
    poses = poses_along(xy, times / rate, np.full(len(times), speed),
                        ground)
    poses[:, :3, 3] += ego_height * poses[:, :3, 2]
    return np.round(times * 1e9 / rate).astype(np.int64), poses
