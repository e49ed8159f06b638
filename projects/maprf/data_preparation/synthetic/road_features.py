"""What the synthetic world's roads carry besides lanes: pedestrian
crossings (quadrilaterals spanning a road), the raised islands of a median
and driveways. Shapely geometry in the world frame's XY plane, metres; the
layout (:mod:`.road_network`) places them. :class:`RoadFeatures` switches
the harder ones off, for measuring what each costs a map model."""
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.ops import substring

__all__ = ['RoadFeatures', 'frame_at', 'crossing_corners', 'median_islands',
           'driveways']


@dataclass(frozen=True)
class RoadFeatures:
    """Which of the world's harder road features a layout has (all by
    default). Switching one off draws the same random numbers, so the
    scenes stay the same but for that feature.

    Attributes:
        cross_profiles (bool): crowns and cross slopes (off: roads flat
            across).
        skewed_crossings (bool): crossings as quadrilaterals along the other
            road at a junction, corners jittered (off: rectangles square to
            their road).
        medians (bool): raised median and splitter islands, with a yellow
            line on each side (off: none).
        driveways (bool): driveways off the main road (off: none).
    """

    cross_profiles: bool = True
    skewed_crossings: bool = True
    medians: bool = True
    driveways: bool = True


def frame_at(line: LineString, s: float) -> tuple:
    """Point, unit tangent and left normal of a line at a station.

    Args:
        line (LineString): a road's centre line, metres.
        s (float): station, metres from its start.

    Returns:
        tuple: point (2,), tangent (2,) and left normal (2,) there.
    """
    a = np.array(line.interpolate(max(s - 0.5, 0)).coords[0])
    b = np.array(line.interpolate(min(s + 0.5, line.length)).coords[0])
    t = (b - a) / np.linalg.norm(b - a)
    return np.array(line.interpolate(s).coords[0]), t, np.array([-t[1], t[0]])


def crossing_corners(rng: np.random.Generator, line: LineString, s: float,
                     half_width: float, depth: float, edge=None,
                     skewed: bool = True) -> tuple:
    """A pedestrian crossing spanning a road: its two across edges run
    along ``edge``, ``depth`` metres apart, and end 0 to 0.4 m beyond the
    road's edges; each corner is then moved by up to 0.2 m along the road
    (a quadrilateral, not a rectangle).

    Args:
        rng (Generator): the scene's random generator.
        line (LineString): the road's centre line, metres.
        s (float): station of the crossing's middle, metres.
        half_width (float): centre line to each road edge, metres.
        depth (float): distance between the across edges, metres.
        edge (ndarray, optional): (2,) direction of the across edges (the
            other road's direction at a junction); default the road's
            normal.
        skewed (bool): False: a rectangle square to the road (``edge``
            and the corner moves ignored; the same random numbers drawn).

    Returns:
        tuple: corners (4, 2), counter-clockwise, and the stripe direction
        (2,), the road's tangent (the zebra's bars run along it).
    """
    p, t, n = frame_at(line, s)
    e = n if edge is None or not skewed else np.asarray(edge, np.float64)
    e = e / np.linalg.norm(e) * np.sign(e @ n)
    sin = e @ n
    back, front = p - t * depth / (2 * sin), p + t * depth / (2 * sin)
    right, left = (half_width + rng.uniform(0, 0.4, 2)) / sin
    corners = np.array([back - e * right, front - e * right,
                        front + e * left, back + e * left])
    moves = rng.uniform(-0.2, 0.2, (4, 1)) * skewed
    return corners + moves * t, t


def median_islands(rng: np.random.Generator, middle: LineString,
                   width: float, keep, cut) -> list:
    """The raised islands of a median: broken by openings of 8 to 15 m
    every 40 to 120 m, noses rounded; pieces under 4 m are dropped.

    Args:
        rng (Generator): the scene's random generator.
        middle (LineString): the median's middle line, metres.
        width (float): the islands' width, metres.
        keep: shapely area the islands stay within.
        cut: shapely area cut out of them (crossings, the junction).

    Returns:
        list: shapely Polygons.
    """
    pieces, s = [], rng.uniform(0, 60)
    while s < middle.length:
        end = s + rng.uniform(40, 120)
        pieces.append(substring(middle, s, min(end, middle.length)).buffer(
            width / 2, cap_style='flat'))
        s = end + rng.uniform(8, 15)
    rounding = 0.45 * width
    area = shapely.union_all(pieces).intersection(keep).difference(cut)
    area = area.buffer(-rounding).buffer(rounding)
    return [p for p in shapely.get_parts(area)
            if p.geom_type == 'Polygon' and p.area > 4 * width]


def driveways(rng: np.random.Generator, line: LineString, half_width: float,
              avoid) -> list:
    """Up to 3 driveways off a road: 4 to 9 m wide, reaching 6 to 20 m
    beyond its edge on a random side, at random stations within 70 m of
    the line's middle; those meeting ``avoid`` are left out.

    Args:
        rng (Generator): the scene's random generator.
        line (LineString): the road's centre line, metres.
        half_width (float): centre line to each road edge, metres.
        avoid: shapely area no driveway may touch (crossings, junction).

    Returns:
        list: shapely Polygons (rectangles from 0.5 m inside the edge).
    """
    out = []
    for _ in range(int(rng.integers(0, 4))):
        p, t, n = frame_at(line, line.length / 2 + rng.uniform(-70, 70))
        n = n * rng.choice([-1, 1])
        half, reach = rng.uniform(2, 4.5), rng.uniform(6, 20)
        base = p + n * (half_width - 0.5)
        tip = p + n * (half_width + reach)
        polygon = Polygon([base - t * half, base + t * half, tip + t * half,
                           tip - t * half])
        if not polygon.intersects(avoid):
            out.append(polygon)
    return out
