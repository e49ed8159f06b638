"""A drive through a log map's lanes, for maps that come without ego poses:
the route is the first chain of lane segments along their successors
that reaches the length asked for (else the longest found; start lanes in
id order, depth first, at most 100 000 chains tried), its centre line
resampled at ``speed / rate`` metres, the ego on the ground at
``ego_height`` with its x axis along the route and its z axis the
ground's normal (so it pitches and rolls with the road, as the real poses
do).

Real Argoverse 2 logs drive 2.5 and 4.7 m/s over 16 s (the two fixture
logs), their ego origin 0.32 m above the ground raster; the defaults drive
5 m/s for 16 s at that height.
"""
from typing import Callable, Dict, List, Tuple

import numpy as np

__all__ = ['lane_route', 'drive_poses']

#: The ego origin's height above the ground (the fixture logs' 0.318 and
#: 0.324, :func:`.log_reader.ego_height`), metres.
EGO_HEIGHT = 0.32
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
    lines = _centrelines(avm)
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
        ValueError: a map whose longest route is under 10 m.
    """
    lines = _centrelines(avm)
    route = lane_route(avm, speed * duration)
    xy = np.concatenate([lines[i][:, :2] for i in route])
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    xy = xy[np.concatenate([[True], step > 1e-6])]  # shared end points
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(
        np.diff(xy, axis=0), axis=1))])
    if s[-1] < 10.0:
        raise ValueError(f'the map\'s longest lane route is {s[-1]:.1f} m, '
                         'too short to drive')
    count = int(min(duration, s[-1] / speed) * rate)
    at = np.arange(count) * speed / rate
    centre = np.stack([np.interp(at, s, xy[:, 0]),
                       np.interp(at, s, xy[:, 1])], 1)
    ahead = np.stack([np.interp(at + 1.0, s, xy[:, 0]),
                      np.interp(at + 1.0, s, xy[:, 1])], 1)
    behind = np.stack([np.interp(at - 1.0, s, xy[:, 0]),
                       np.interp(at - 1.0, s, xy[:, 1])], 1)
    heading = ahead - behind
    heading /= np.linalg.norm(heading, axis=1, keepdims=True)
    return ((np.arange(count) * 1e9 / rate).astype(np.int64),
            _poses_on_ground(centre, heading, ground, ego_height))


def _poses_on_ground(xy, heading, ground, ego_height, half=1.5):
    """(T, 4, 4) poses at ``xy`` facing ``heading`` (both (T, 2)), on the
    ground's tangent plane over a 2 * ``half`` metre footprint."""
    left = np.stack([-heading[:, 1], heading[:, 0]], 1)
    z = ground(xy[:, 0], xy[:, 1])
    rise = (ground(*(xy + half * heading).T) -
            ground(*(xy - half * heading).T)) / (2 * half)
    tilt = (ground(*(xy + half * left).T) -
            ground(*(xy - half * left).T)) / (2 * half)
    forward = np.column_stack([heading, rise])
    side = np.column_stack([left, tilt])
    up = np.cross(forward, side)
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    forward /= np.linalg.norm(forward, axis=1, keepdims=True)
    side = np.cross(up, forward)
    poses = np.tile(np.eye(4), (len(xy), 1, 1))
    poses[:, :3, 0], poses[:, :3, 1], poses[:, :3, 2] = forward, side, up
    poses[:, :3, 3] = np.column_stack([xy, z]) + ego_height * up
    return poses
