"""GT map elements of an Argoverse 2 log's vector map, in 3D.

After MapTRv2's AV2 converter (``tools/maptrv2/custom_av2_map_converter``),
per log rather than per frame, so that an element keeps one instance id in
every frame of the log:

- ``divider`` (0): the lane-segment boundaries that carry paint (every mark
  type but ``NONE``; a boundary shared by two lanes counts once), pieces of
  one mark type that meet end to end merged into one line.
- ``ped_crossing`` (1): the crossing polygons, those that overlap and run
  within ``crossing_angle`` degrees of each other merged (union), as closed
  rings (counter-clockwise, first point repeated last).
- ``boundary`` (2): the outline of the union of the drivable areas: every
  exterior ring (clockwise) and interior ring (counter-clockwise).

All points keep the map's own heights (the AV2 map is 3D; where a union
creates a vertex, GEOS interpolates its z). Frame: city, metres. Clipping
to a frame's perception range happens later (:func:`frame_elements` of the
converters' kit), so a clipped ring becomes open pieces.

Differences from MapTRv2 (also in docs/datasets.md): MapTRv2 takes as
dividers the boundaries between neighbouring non-intersection lanes,
chained along predecessors and successors, whatever their paint; here
the mark type decides (``NONE`` out, ``UNKNOWN`` in, junctions included).
MapTRv2 merges crossings whose bounding boxes overlap, per frame after
clipping, and joins a clipped crossing's pieces into one line; here the
polygons must overlap, merging is per log, and pieces stay separate
elements with one instance id. MapTRv2 clips to the range shrunk by
0.2 m; here to the range. Near-duplicate dividers (IoU of 1 m buffers)
are not removed here, only exact duplicates.
"""
from typing import List, Sequence

import numpy as np
import shapely
from shapely.geometry.polygon import orient

from ...structures import line_parts, polygon_parts, union_rings
from ..converters import WorldElement

__all__ = ['overlap_groups', 'map_dividers', 'map_crossings',
           'map_boundaries', 'log_map_elements']

#: MapTRv2 merges crossings whose long axes agree to 1 - |cos| < 0.01.
CROSSING_ANGLE = float(np.degrees(np.arccos(0.99)))


def overlap_groups(polygons: Sequence, axes: np.ndarray,
                   max_angle: float = 15.0) -> List[List[int]]:
    """Groups of polygons to merge: those that overlap and whose axes run
    within ``max_angle`` degrees of each other (crossings meeting at a
    corner of a junction stay apart); transitive.

    Args:
        polygons (Sequence): N shapely polygons (XY is used).
        axes (ndarray): (N, 2) unit direction of each polygon.
        max_angle (float): the largest angle between axes, degrees.

    Returns:
        list[list[int]]: the groups, as indices into ``polygons``.
    """
    parent = list(range(len(polygons)))

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i

    cos = np.cos(np.deg2rad(max_angle))
    for i in range(len(polygons)):
        for j in range(i + 1, len(polygons)):
            if (abs(float(np.dot(axes[i], axes[j]))) >= cos
                    and polygons[i].intersects(polygons[j])):
                parent[root(j)] = root(i)
    groups = {}
    for i in range(len(polygons)):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def _mark_name(mark) -> str:
    return mark.value if hasattr(mark, 'value') else str(mark)


def _line_key(xyz: np.ndarray) -> tuple:
    """The same key for a polyline and its reverse (centimetres, XY)."""
    xy = np.round(xyz[:, :2] * 100).astype(np.int64)
    forward, backward = tuple(map(tuple, xy)), tuple(map(tuple, xy[::-1]))
    return min(forward, backward)


def map_dividers(avm) -> List[np.ndarray]:
    """Painted lane boundaries, merged end to end per mark type.

    Args:
        avm (ArgoverseStaticMap): the log's map.

    Returns:
        list[ndarray]: polylines (V, 3), city frame, metres.
    """
    by_mark = {}
    for lane in avm.vector_lane_segments.values():
        for boundary, mark in ((lane.left_lane_boundary, lane.left_mark_type),
                               (lane.right_lane_boundary,
                                lane.right_mark_type)):
            name = _mark_name(mark)
            xyz = np.asarray(boundary.xyz, np.float64)
            if name == 'NONE' or len(xyz) < 2:
                continue
            by_mark.setdefault(name, {})[_line_key(xyz)] = xyz
    out = []
    for name in sorted(by_mark):
        merged = shapely.line_merge(
            shapely.MultiLineString(list(by_mark[name].values())))
        out += [np.asarray(g.coords) for g in line_parts(merged)]
    return out


def map_crossings(avm, max_angle: float = CROSSING_ANGLE
                  ) -> List[np.ndarray]:
    """Pedestrian crossings, overlapping parallel ones merged.

    Args:
        avm (ArgoverseStaticMap): the log's map.
        max_angle (float): crossings merge when they overlap and their
            edges run within this angle, degrees.

    Returns:
        list[ndarray]: closed rings (V, 3), counter-clockwise, city frame,
        metres.
    """
    polygons, axes = [], []
    for crossing in avm.vector_pedestrian_crossings.values():
        edge = crossing.edge1.xyz[-1, :2] - crossing.edge1.xyz[0, :2]
        for polygon in polygon_parts(shapely.Polygon(crossing.polygon)):
            polygons.append(polygon)
            axes.append(edge / max(np.linalg.norm(edge), 1e-9))
    out = []
    for group in overlap_groups(polygons, np.array(axes), max_angle):
        merged = shapely.union_all([polygons[i] for i in group])
        for polygon in polygon_parts(merged):
            out.append(np.asarray(orient(polygon, 1.0).exterior.coords))
    return out


def map_boundaries(avm) -> List[np.ndarray]:
    """The rings of the union of the drivable areas.

    Args:
        avm (ArgoverseStaticMap): the log's map.

    Returns:
        list[ndarray]: closed rings (V, 3), exteriors clockwise, interiors
        counter-clockwise, city frame, metres.
    """
    areas = [p for area in avm.vector_drivable_areas.values()
             if len(area.xyz) >= 3
             for p in polygon_parts(shapely.Polygon(area.xyz))]
    return union_rings(areas)


def log_map_elements(avm, crossing_angle: float = CROSSING_ANGLE
                     ) -> List[WorldElement]:
    """All GT map elements of a log, with instance ids 1..N.

    Args:
        avm (ArgoverseStaticMap): the log's map.
        crossing_angle (float): see :func:`map_crossings`, degrees.

    Returns:
        list[WorldElement]: dividers, then crossings, then boundaries;
        points (V, 3) city frame, metres.
    """
    polylines = ([(0, p) for p in map_dividers(avm)] +
                 [(1, p) for p in map_crossings(avm, crossing_angle)] +
                 [(2, p) for p in map_boundaries(avm)])
    elements = []
    for label, points in polylines:
        if points.shape[1] != 3 or not np.isfinite(points).all():
            raise ValueError('the vector map has an element without finite '
                             '3D points')
        elements.append(WorldElement(len(elements) + 1, label, points))
    return elements
