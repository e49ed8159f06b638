"""The ego vehicle's drive through a synthetic scene: along a lane with a
varying speed, sometimes changing lanes or turning at the junction; poses
follow the road surface (pitch and roll from the wheel contact points)."""
import numpy as np

from ...structures import densify_polyline
from .road_network import RoadLayout

__all__ = ['random_path', 'poses_along']

WHEELBASE = 2.8  # rear axle to front axle, metres
TRACK = 1.6  # left to right wheels, metres


def _resample(points, spacing=0.25):
    """A dense XY path every ~``spacing`` metres."""
    return densify_polyline(points, spacing)


def _station(points, point):
    return int(np.argmin(np.linalg.norm(points - point, axis=1)))


def _bezier(p0, p1, p2, p3, num=40):
    t = np.linspace(0, 1, num)[:, None]
    return ((1 - t)**3 * p0 + 3 * (1 - t)**2 * t * p1 + 3 *
            (1 - t) * t**2 * p2 + t**3 * p3)


def _turn(rng, main, start, layout):
    """A path that leaves ``main`` (dense lane) at the junction into a side
    road lane that goes on for at least 30 m, joined by a cubic Bezier; or
    None if there is no such lane."""
    reach = int(12 / 0.25)
    candidates = []
    for lane in layout.side_lanes:
        side = _resample(lane.points)
        j = _station(side, layout.junction)
        if j + reach + int(30 / 0.25) < len(side):
            candidates.append((side, j, lane))
    j_main = _station(main, layout.junction)
    i0 = j_main - reach
    if not candidates or i0 < start + 8:
        return None
    side, j_side, lane = candidates[int(rng.integers(0, len(candidates)))]
    i1 = j_side + reach
    d0 = main[i0] - main[i0 - 1]
    d1 = side[i1 + 1] - side[i1]
    d0, d1 = d0 / np.linalg.norm(d0), d1 / np.linalg.norm(d1)
    gap = np.linalg.norm(side[i1] - main[i0])
    curve = _bezier(main[i0], main[i0] + d0 * gap * 0.45,
                    side[i1] - d1 * gap * 0.45, side[i1])
    return _resample(np.concatenate([main[start:i0], curve,
                                     side[i1 + 1:]])), lane


def random_path(rng: np.random.Generator, layout: RoadLayout) -> tuple:
    """A drive through the layout.

    Args:
        rng (Generator): the scene's random generator.
        layout (RoadLayout): the roads.

    Returns:
        tuple: ``path`` (V, 2) dense (0.25 m) XY polyline from where the
        drive may start, and ``lanes`` (the Lane objects the path uses, so
        vehicles stay off them).
    """
    forward = [lane for lane in layout.lanes if lane.forward]
    lane = forward[int(rng.integers(0, len(forward)))]
    main = _resample(lane.points)
    used = [lane]
    start = _station(main, np.zeros(2)) - int(rng.uniform(20, 50) / 0.25)
    start = max(start, 0)
    if layout.junction is not None and rng.random() < 0.35:
        turn = _turn(rng, main, start, layout)
        if turn is not None:
            path, side_lane = turn
            return path, used + [side_lane]
    others = [o for o in forward if abs(o.index - lane.index) == 1]
    if others and rng.random() < 0.3:
        other = others[int(rng.integers(0, len(others)))]
        used.append(other)
        target = _resample(other.points)
        offset = _station(target, main[start])
        n = min(len(main) - start, len(target) - offset)
        blend_start = int(rng.uniform(5, 25) / 0.25)
        w = np.clip((np.arange(n) - blend_start) / (rng.uniform(30, 50) /
                                                   0.25), 0, 1)
        w = (w * w * (3 - 2 * w))[:, None]
        return _resample(main[start:start + n] * (1 - w) +
                         target[offset:offset + n] * w), used
    return main[start:], used


def poses_along(path: np.ndarray, times: np.ndarray, speed: np.ndarray,
                height_fn) -> np.ndarray:
    """Ego poses along a path.

    Args:
        path (ndarray): (V, 2) dense XY path, world frame, metres.
        times (ndarray): (T,) frame times, seconds from the first frame.
        speed (ndarray): (T,) speed at each frame, m/s.
        height_fn (callable): road-level height z(x, y), numpy arrays.

    Returns:
        ndarray: (T, 4, 4) ego2global: origin on the ground under the rear
        axle centre, x along the path, pitch and roll from the surface under
        the wheels.
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s_path = np.concatenate([[0], np.cumsum(seg)])
    dt = np.diff(times, prepend=times[0])
    s = np.cumsum(speed * dt)
    s = np.clip(s, 0, s_path[-1] - WHEELBASE - 1)
    xy = np.stack([np.interp(s, s_path, path[:, k]) for k in range(2)], 1)
    ahead = np.stack(
        [np.interp(s + 1.0, s_path, path[:, k]) for k in range(2)], 1)
    heading = ahead - xy
    heading /= np.linalg.norm(heading, axis=1, keepdims=True)
    left = np.stack([-heading[:, 1], heading[:, 0]], 1)
    rear = height_fn(xy[:, 0], xy[:, 1])
    front_xy = xy + heading * WHEELBASE
    front = height_fn(front_xy[:, 0], front_xy[:, 1])
    left_z = height_fn(*(xy + left * TRACK / 2).T)
    right_z = height_fn(*(xy - left * TRACK / 2).T)
    forward = np.concatenate([heading * WHEELBASE, (front - rear)[:, None]],
                             1)
    forward /= np.linalg.norm(forward, axis=1, keepdims=True)
    side = np.concatenate([left * TRACK, (left_z - right_z)[:, None]], 1)
    up = np.cross(forward, side)
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    lateral = np.cross(up, forward)
    poses = np.tile(np.eye(4), (len(times), 1, 1))
    poses[:, :3, 0], poses[:, :3, 1], poses[:, :3, 2] = forward, lateral, up
    poses[:, :3, 3] = np.concatenate([xy, rear[:, None]], 1)
    return poses
