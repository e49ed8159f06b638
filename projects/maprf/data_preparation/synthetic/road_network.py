"""Procedural road layouts of the synthetic world.

A scene has a main road through the origin (straight or curved, 2 to 4
lanes of about 3.5 m, one- or two-way, sometimes with a raised median) and,
often, a side road meeting it at a junction (a 'T' or a cross) with rounded
corners, sometimes with a splitter island at its mouth; driveways leave the
main road here and there. Dividers are the lane boundaries (solid or double
yellow between directions, a yellow line on each side of a median, dashed
white between lanes of one direction), cut at junctions and crossings;
boundaries are the rings of the drivable area's outline (as in Argoverse
2: one ring around the whole road network, run along the scene's edge
where the roads leave it, far from any drive, and one around each
island), at raised curbs or at plain road edges;
pedestrian crossings (zebras) are quadrilaterals spanning the road at the
junction's arms (skewed along the other road where the arms meet at an
angle) and sometimes mid-block. Each road has a cross profile (crown and
cross slope, :mod:`.road_surface`). All in the world frame's XY plane,
metres.
"""
from dataclasses import dataclass, field
from typing import List

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box

from ...structures import (densify_polyline, line_parts, offset_polyline,
                           union_rings)
from .road_features import (RoadFeatures, crossing_corners, driveways,
                            frame_at, median_islands)
from .road_surface import RoadProfile
from .world import MapDescription, Marking

__all__ = ['Lane', 'RoadLayout', 'random_layout']

#: Half-size of the square the layout covers, metres.
EXTENT = 130.0
#: Spacing of the vertices of map elements, metres.
VERTEX_SPACING = 1.0


@dataclass
class Lane:
    """A lane's centre line in its driving direction.

    Attributes:
        points (ndarray): (V, 2) dense centre line, metres.
        road (int): 0 main road, 1 side road.
        index (int): lane index from the road's right edge (in the road's
            drawing direction), for neighbours.
        forward (bool): drives along the road's drawing direction.
    """

    points: np.ndarray
    road: int
    index: int
    forward: bool


@dataclass
class RoadLayout:
    """A scene's roads.

    Attributes:
        description (MapDescription): what to paint.
        elements (list[tuple[int, ndarray]]): map elements as (class id,
            (V, 2) polyline; rings closed), vertices every ~1 m.
        lanes (list[Lane]): the main road's lane centre lines, for the ego
            and vehicles.
        junction (ndarray, optional): (2,) where the side road meets the
            main road, or None.
        side_lanes (list[Lane]): the side road's lanes (empty without a
            junction).
        profiles (list[RoadProfile]): the roads' cross profiles (crown,
            cross slope) for the road surface.
    """

    description: MapDescription
    elements: list
    lanes: List[Lane]
    junction: object = None
    side_lanes: List[Lane] = field(default_factory=list)
    profiles: List[RoadProfile] = field(default_factory=list)


def _centreline(rng, anchor, heading, length, straight, at=0.0):
    """A dense (0.5 m) centre line of arcs and straights whose point at
    station ``at`` (metres) is ``anchor``."""
    step = 0.5
    num = int(length / step) + 1
    curvature = np.zeros(num)
    if not straight:
        s = 0
        while s < num:
            run = int(rng.uniform(40, 100) / step)
            radius = rng.uniform(120, 400)
            curvature[s:s + run] = (rng.choice([-1, 0, 1]) / radius)
            s += run
    angle = heading + np.concatenate([[0], np.cumsum(curvature[:-1] * step)])
    xy = np.cumsum(
        np.stack([np.cos(angle), np.sin(angle)], 1) * step, axis=0)
    return xy - xy[int(at / step)] + anchor


def _densify(line, spacing=VERTEX_SPACING):
    """(V, 2) vertices at most ``spacing`` metres apart along a shapely
    line, its corners kept (the dense input is simplified to 2 cm first)."""
    return densify_polyline(np.asarray(line.simplify(0.02).coords), spacing)


def _rotate(v, angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


@dataclass
class _Road:
    """A road: centre line, lanes and median (offsets in its drawing
    direction, positive to the left, metres)."""

    line: LineString
    lanes: int
    lane_width: float
    two_way: bool
    median: float = 0.0  # between the two yellow lines
    island: float = 0.0  # raised island centred in the median
    # False: the median switched off (RoadFeatures), its island still
    # drawn, then dropped, so that the random numbers stay in step
    has_median: bool = True

    @property
    def width(self):
        return self.lanes * self.lane_width + self.median

    @property
    def right(self):
        """Lanes driving along the drawing direction (on the right)."""
        return self.lanes // 2 if self.two_way else self.lanes

    def lane_edge(self, k):
        """Offset of lane k's right edge."""
        return (-self.width / 2 + k * self.lane_width +
                (self.median if k >= self.right else 0.0))

    @property
    def median_offset(self):
        """Offset of the median's middle."""
        return self.lane_edge(self.right) - self.median / 2


def _divider_lines(road):
    """(offset, colour, pattern) of each divider line of a road."""
    lines = []
    for k in range(1, road.lanes):
        if road.two_way and k == road.right and road.median > 0:
            lines += [(road.lane_edge(k) - road.median, 'yellow', 'solid'),
                      (road.lane_edge(k), 'yellow', 'solid')]
        elif road.two_way and k == road.right:
            lines.append((road.lane_edge(k), 'yellow',
                          'double' if road.lanes > 2 else 'solid'))
        else:
            lines.append((road.lane_edge(k), 'white', 'dashed'))
    return lines


def _lane_markings(road, cut):
    """Divider markings and elements of a road, minus the ``cut`` area."""
    markings, elements = [], []
    centre = np.asarray(road.line.coords)
    for offset, colour, pattern in _divider_lines(road):
        line = LineString(offset_polyline(centre, offset))
        for piece in line_parts(line.difference(cut)):
            if piece.length < 5.0:
                continue
            points = _densify(piece)
            markings.append(Marking(points, colour, pattern))
            elements.append((0, points))
    return markings, elements


def _lanes(road, road_index):
    lanes = []
    for k in range(road.lanes):
        offset = road.lane_edge(k) + road.lane_width / 2
        line = offset_polyline(np.asarray(road.line.coords), offset)
        forward = k < road.right
        lanes.append(
            Lane(line if forward else line[::-1], road_index, k, forward))
    return lanes


def _median(rng, two_way, chance, on=True):
    """(median, island, on) of a new road, widths in metres: with
    ``chance`` (two-way roads only) a raised island of 0.5 to 2 m with 0.15
    to 0.4 m to the yellow line on each side, else none; not ``on``: no
    median, the island's width kept for :func:`_islands` to drop."""
    if not two_way or rng.random() >= chance:
        return 0.0, 0.0, on
    island = rng.uniform(0.5, 2.0)
    median = island + 2 * rng.uniform(0.15, 0.4)
    return (median if on else 0.0), island, on


def _islands(rng, road, keep, cut):
    """The raised islands of a road's median (none without one)."""
    if road.island <= 0:
        return []
    middle = LineString(
        offset_polyline(np.asarray(road.line.coords), road.median_offset))
    islands = median_islands(rng, middle, road.island, keep, cut)
    return islands if road.has_median else []


def _cross_profile(rng, half_width, on=True):
    """A random cross profile: (crown, cross slope). A crown of 0.5 to 2.5 %
    of the half width (3 roads in 4), a cross slope of 1 to 3 % either way
    (the other roads, and 2 in 5 of the crowned); (0, 0) if not ``on``."""
    crown = (rng.uniform(0.005, 0.025) * half_width
             if rng.random() < 0.75 else 0.0)
    slope = 0.0
    if crown == 0 or rng.random() < 0.4:
        slope = rng.uniform(0.01, 0.03) * rng.choice([-1, 1])
    return (crown, slope) if on else (0.0, 0.0)


def _side_profiles(rng, side, at, clear, on):
    """The profile of a side road, as an arm on each side of its junction
    station ``at`` (one arm for a T), each fading in ``clear`` metres from
    the junction (the main road's profile runs through the junction)."""
    coords = np.asarray(side.line.coords)
    station = np.concatenate([[0], np.cumsum(np.linalg.norm(
        np.diff(coords, axis=0), axis=1))])
    junction = np.asarray(side.line.interpolate(at).coords[0])
    crown, slope = _cross_profile(rng, side.width / 2, on)
    profiles = []
    for arm, sign in ((coords[station > at + 0.1], 1),
                      (coords[station < at - 0.1][::-1], -1)):
        if len(arm) > 1:  # the reversed arm's left is the road's right
            profiles.append(RoadProfile(np.vstack([junction, arm]),
                                        side.width / 2, crown, sign * slope,
                                        clear))
    return profiles


@dataclass
class _Junction:
    """Where the side road meets the main road: the point (2,), the
    stations there along the main and the side road's centre lines, the
    side road's angle from the main road's tangent (radians) and the
    corner radius, metres."""

    road: _Road
    point: np.ndarray
    main_at: float
    side_at: float
    angle: float
    radius: float

    def clear(self, main):
        """Metres along the side road from the junction to where it
        leaves the main road and its rounded corners."""
        return main.width / (2 * abs(np.sin(self.angle))) + self.radius


def _roads(rng, medians):
    """The main road and, in about 2 scenes of 3, a side road (T or cross)
    meeting it at 65 to 115 degrees; (main, junction or None). Medians
    only if ``medians``."""
    heading = rng.uniform(-np.pi, np.pi)
    length = 3 * EXTENT  # leaves the scene box at any heading
    line = LineString(
        _centreline(rng, np.zeros(2), heading, length,
                    straight=rng.random() < 0.4, at=length / 2))
    lanes, lane_width = int(rng.integers(2, 5)), rng.uniform(3.3, 3.7)
    two_way = rng.random() < 0.75
    main = _Road(line, lanes, lane_width, two_way,
                 *_median(rng, two_way, 0.4, medians))
    if rng.random() >= 0.65:
        return main, None
    main_at = main.line.length / 2 + rng.uniform(-15, 45)
    p, t, _ = frame_at(main.line, main_at)
    angle = np.deg2rad(rng.uniform(65, 115)) * rng.choice([-1, 1])
    d = _rotate(t, angle)
    start = p if rng.random() < 0.5 else p - d * EXTENT * 1.5  # T or +
    side_line = LineString(
        _centreline(rng, start, np.arctan2(d[1], d[0]),
                    EXTENT * 1.5 + np.linalg.norm(start - p),
                    straight=True))
    side = _Road(side_line, 2, rng.uniform(3.2, 3.6), True,
                 *_median(rng, True, 0.4, medians))
    return main, _Junction(side, p, main_at,
                           side_line.project(shapely.Point(p)), angle,
                           rng.uniform(5, 9))


def _crossings(rng, main, junction, skewed):
    """Crossings at every arm of the junction, across edges along the
    other road, and, in about 1 scene of 3, one mid-block within 10
    degrees of square (all square if not ``skewed``)."""
    crossings = []
    if junction is not None:
        side = junction.road
        sin = abs(np.sin(junction.angle))
        depth = rng.uniform(3.0, 6.0)
        _, t, _ = frame_at(main.line, junction.main_at)
        gap = (side.width / (2 * sin) + junction.radius + depth / (2 * sin)
               + 1.0)
        for s in (junction.main_at - gap, junction.main_at + gap):
            crossings.append(crossing_corners(
                rng, main.line, s, main.width / 2, depth,
                edge=_rotate(t, junction.angle), skewed=skewed))
        gap = junction.clear(main) + depth / (2 * sin) + 1.0
        for s in (junction.side_at + gap, junction.side_at - gap):
            if 0 < s < side.line.length:
                crossings.append(crossing_corners(
                    rng, side.line, s, side.width / 2, depth, edge=t,
                    skewed=skewed))
    if rng.random() < 0.35:
        s = main.line.length / 2 + rng.choice([-1, 1]) * rng.uniform(20, 60)
        if junction is None or abs(s - junction.main_at) > 30:
            _, _, n = frame_at(main.line, s)
            crossings.append(crossing_corners(
                rng, main.line, s, main.width / 2, rng.uniform(3.0, 6.0),
                edge=_rotate(n, np.deg2rad(rng.uniform(-10, 10))),
                skewed=skewed))
    return crossings


def random_layout(rng: np.random.Generator,
                  features: RoadFeatures = RoadFeatures()) -> RoadLayout:
    """A random road layout around the origin.

    Args:
        rng (Generator): the scene's random generator.
        features (RoadFeatures): which harder features it has (the same
            random numbers are drawn whichever are off).

    Returns:
        RoadLayout
    """
    main, junction = _roads(rng, features.medians)
    roads = [main] + ([junction.road] if junction else [])
    polygons = [r.line.buffer(r.width / 2, cap_style='flat') for r in roads]
    road_area = shapely.union_all(polygons)
    scene = box(-EXTENT, -EXTENT, EXTENT, EXTENT)
    # Dividers stop at the other road (the junction) and at crossings.
    cuts = [[], []]
    junction_zone = shapely.Polygon()
    if junction is not None:  # round the inner corners (closing)
        radius = junction.radius
        road_area = road_area.buffer(radius).buffer(-radius)
        cuts[0].append(polygons[1].buffer(radius + 2.0))
        cuts[1].append(polygons[0].buffer(radius + 2.0))
        junction_zone = polygons[1].buffer(radius + 3.0)
    crossings = _crossings(rng, main, junction, features.skewed_crossings)
    zebras = [Polygon(corners).buffer(1.5) for corners, _ in crossings]
    walks = shapely.union_all(
        [Polygon(corners).buffer(0.3) for corners, _ in crossings])

    entrances = driveways(rng, main.line, main.width / 2, shapely.union_all(
        zebras + [junction_zone.buffer(6.0)]))
    mouth = rng.uniform(1.5, 3.0) if entrances else 0.0
    if not features.driveways:
        entrances = []
    if entrances:  # rounded mouths
        road_area = shapely.union_all([road_area] + entrances).buffer(
            mouth).buffer(-mouth)
    islands = _islands(rng, main, scene.buffer(-3.0),
                       shapely.union_all([junction_zone, walks]))
    if junction is not None:  # a splitter island at the side road's mouth
        reach = junction.clear(main) + rng.uniform(12, 30)
        islands += _islands(
            rng, junction.road, shapely.Point(junction.point).buffer(reach),
            shapely.union_all([polygons[0].buffer(junction.radius + 3.0),
                               walks]))
    road_area = road_area.intersection(scene).difference(
        shapely.union_all(islands))

    markings, elements = [], []
    outside = scene.difference(scene.buffer(-1.0))
    for road, cut in zip(roads, cuts):
        road_markings, road_elements = _lane_markings(
            road, shapely.union_all(cut + zebras + [outside]))
        markings += road_markings
        elements += road_elements
    for corners, _ in crossings:
        ring = np.concatenate([corners, corners[:1]])
        elements.append((1, _densify(LineString(ring))))
    for ring in union_rings([road_area]):  # as Argoverse 2's boundaries
        elements.append((2, _densify(LineString(ring))))

    curbs = rng.random() < 0.7
    sidewalk = None
    if curbs:
        sidewalk = road_area.buffer(rng.uniform(2.0, 4.0)).difference(
            road_area).intersection(scene)
    profiles = [RoadProfile(np.asarray(main.line.coords), main.width / 2,
                            *_cross_profile(rng, main.width / 2,
                                            features.cross_profiles))]
    if junction is not None:
        profiles += _side_profiles(rng, junction.road, junction.side_at,
                                   junction.clear(main),
                                   features.cross_profiles)
    description = MapDescription(road_area, sidewalk, markings, crossings,
                                 curb_height=0.15 if curbs else 0.0)
    return RoadLayout(description, elements, _lanes(main, 0),
                      None if junction is None else junction.point,
                      _lanes(junction.road, 1) if junction else [],
                      profiles)
