"""Procedural road layouts of the synthetic world.

A scene has a main road through the origin (straight or curved, 2 to 4
lanes of about 3.5 m, one- or two-way) and, often, a side road meeting it
at a junction (a 'T' or a cross) with rounded corners. Dividers are the
lane boundaries (solid or double yellow between directions, dashed white
between lanes of one direction), cut at junctions and crossings; boundaries
are the outline of the drivable area, at raised curbs or at plain road
edges; pedestrian crossings (zebras) sit at the junction's arms and
sometimes mid-block. All in the world frame's XY plane, metres.
"""
from dataclasses import dataclass, field
from typing import List

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box

from ...structures import densify_polyline, offset_polyline
from .world import MapDescription, Marking

__all__ = ['Lane', 'RoadLayout', 'random_layout', 'line_parts']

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
    """

    description: MapDescription
    elements: list
    lanes: List[Lane]
    junction: object = None
    side_lanes: List[Lane] = field(default_factory=list)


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


def line_parts(geometry) -> list:
    """The non-empty LineStrings of a shapely geometry (any nesting)."""
    parts = []
    for g in shapely.get_parts(geometry):
        if g.geom_type == 'LineString' and g.length > 0:
            parts.append(g)
        elif g.geom_type != 'LineString':  # collections and multi-parts
            parts += line_parts(g) if hasattr(g, 'geoms') else []
    return parts


def _frame_at(line, s):
    """Point, unit tangent and left normal of a LineString at station s."""
    a = np.array(line.interpolate(max(s - 0.5, 0)).coords[0])
    b = np.array(line.interpolate(min(s + 0.5, line.length)).coords[0])
    t = (b - a) / np.linalg.norm(b - a)
    return np.array(line.interpolate(s).coords[0]), t, np.array([-t[1], t[0]])


def _crossing(line, s, road_width, depth):
    """A zebra crossing across a road at station s: its corners (4, 2) and
    the stripe direction (the bars run along the road)."""
    p, t, n = _frame_at(line, s)
    half = road_width / 2
    corners = np.array([
        p - t * depth / 2 - n * half, p + t * depth / 2 - n * half,
        p + t * depth / 2 + n * half, p - t * depth / 2 + n * half
    ])
    return corners, t


@dataclass
class _Road:
    line: LineString
    lanes: int
    lane_width: float
    two_way: bool

    @property
    def width(self):
        return self.lanes * self.lane_width


def _lane_markings(road, cut):
    """Divider markings and elements of a road, minus the ``cut`` area."""
    markings, elements = [], []
    right = road.lanes // 2 if road.two_way else road.lanes
    for k in range(1, road.lanes):
        offset = -road.width / 2 + k * road.lane_width
        if road.two_way and k == right:
            colour, pattern = 'yellow', 'double' if road.lanes > 2 else 'solid'
        else:
            colour, pattern = 'white', 'dashed'
        centre = np.asarray(road.line.coords)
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
    right = road.lanes // 2 if road.two_way else road.lanes
    for k in range(road.lanes):
        offset = -road.width / 2 + (k + 0.5) * road.lane_width
        line = offset_polyline(np.asarray(road.line.coords), offset)
        forward = k < right
        lanes.append(
            Lane(line if forward else line[::-1], road_index, k, forward))
    return lanes


def random_layout(rng: np.random.Generator) -> RoadLayout:
    """A random road layout around the origin.

    Args:
        rng (Generator): the scene's random generator.

    Returns:
        RoadLayout
    """
    heading = rng.uniform(-np.pi, np.pi)
    length = 3 * EXTENT  # leaves the scene box at any heading
    main = _Road(
        LineString(
            _centreline(rng, np.zeros(2), heading, length,
                        straight=rng.random() < 0.4, at=length / 2)),
        int(rng.integers(2, 5)), rng.uniform(3.3, 3.7),
        rng.random() < 0.75)
    roads = [main]
    junction, side_at = None, None
    if rng.random() < 0.65:
        side_at = main.line.length / 2 + rng.uniform(-15, 45)
        p, t, n = _frame_at(main.line, side_at)
        angle = np.deg2rad(rng.uniform(65, 115)) * rng.choice([-1, 1])
        d = np.array([
            t[0] * np.cos(angle) - t[1] * np.sin(angle),
            t[0] * np.sin(angle) + t[1] * np.cos(angle)
        ])
        start = p if rng.random() < 0.5 else p - d * EXTENT * 1.5  # T or +
        side_line = LineString(
            _centreline(rng, start, np.arctan2(d[1], d[0]),
                        EXTENT * 1.5 + np.linalg.norm(start - p),
                        straight=True))
        roads.append(
            _Road(side_line, 2, rng.uniform(3.2, 3.6), True))
        junction = p
    polygons = [r.line.buffer(r.width / 2, cap_style='flat') for r in roads]
    road_area = shapely.union_all(polygons)
    if junction is not None:  # round the inner corners (closing)
        radius = rng.uniform(5, 9)
        road_area = road_area.buffer(radius).buffer(-radius)
    scene = box(-EXTENT, -EXTENT, EXTENT, EXTENT)
    road_area = road_area.intersection(scene)

    crossings = []
    # Dividers stop at the other road (the junction) and at crossings.
    cuts = [[], []]
    depth = rng.uniform(3.0, 5.0)
    if junction is not None:
        side = roads[1]
        sin = abs(np.sin(angle))
        gap = side.width / (2 * sin) + radius + depth / 2 + 1.0
        for s in (side_at - gap, side_at + gap):
            crossings.append(_crossing(main.line, s, main.width, depth))
        side_s = (main.width / (2 * sin) + radius + depth / 2 + 1.0 +
                  side.line.project(shapely.Point(junction)))
        if side_s < side.line.length:
            crossings.append(_crossing(side.line, side_s, side.width, depth))
        cuts[0].append(polygons[1].buffer(radius + 2.0))
        cuts[1].append(polygons[0].buffer(radius + 2.0))
    if rng.random() < 0.35:
        s = main.line.length / 2 + rng.choice([-1, 1]) * rng.uniform(20, 60)
        if side_at is None or abs(s - side_at) > 30:
            crossings.append(_crossing(main.line, s, main.width, depth))
    zebras = [Polygon(corners).buffer(1.5) for corners, _ in crossings]
    inner = scene.buffer(-1.0)
    outside = scene.difference(inner)

    markings, elements = [], []
    for road, cut in zip(roads, cuts):
        road_markings, road_elements = _lane_markings(
            road, shapely.union_all(cut + zebras + [outside]))
        markings += road_markings
        elements += road_elements
    for corners, _ in crossings:
        ring = np.concatenate([corners, corners[:1]])
        elements.append((1, _densify(LineString(ring))))
    outline = shapely.union_all(
        [shapely.boundary(p) for p in shapely.get_parts(road_area)])
    outline = shapely.line_merge(outline.intersection(inner))
    for piece in line_parts(outline):
        if piece.length >= 2.0:
            elements.append((2, _densify(piece)))

    curbs = rng.random() < 0.7
    sidewalk = None
    if curbs:
        sidewalk = road_area.buffer(rng.uniform(2.0, 4.0)).difference(
            road_area).intersection(scene)
    description = MapDescription(road_area, sidewalk, markings, crossings,
                                 curb_height=0.15 if curbs else 0.0)
    return RoadLayout(description, elements, _lanes(main, 0), junction,
                      _lanes(roads[1], 1) if len(roads) > 1 else [])
