"""The parts of shapely geometries that become map elements: the lines of
any (nested) geometry, its valid polygons, and the rings of a union of
polygons. Frame and units are the input's (e.g. world frame, metres)."""
from typing import List, Sequence

import numpy as np
import shapely
from shapely.geometry.polygon import orient

__all__ = ['line_parts', 'polygon_parts', 'union_rings']


def line_parts(geometry) -> list:
    """The non-empty LineStrings of a shapely geometry (any nesting).

    Args:
        geometry: a shapely geometry (lines, collections, multi-parts;
            other parts are left out).

    Returns:
        list: shapely LineStrings of positive length.
    """
    parts = []
    for g in shapely.get_parts(geometry):
        if g.geom_type == 'LineString' and g.length > 0:
            parts.append(g)
        elif g.geom_type != 'LineString':  # collections and multi-parts
            parts += line_parts(g) if hasattr(g, 'geoms') else []
    return parts


def polygon_parts(geometry) -> list:
    """The non-empty polygons of a geometry (made valid; any nesting).

    Args:
        geometry: a shapely geometry.

    Returns:
        list: shapely Polygons.
    """
    out = []
    for part in shapely.get_parts(shapely.make_valid(geometry)):
        if part.geom_type == 'Polygon':
            out += [] if part.is_empty else [part]
        elif hasattr(part, 'geoms'):
            out += polygon_parts(part)
    return out


def union_rings(polygons: Sequence) -> List[np.ndarray]:
    """The rings of the union of polygons: every exterior (clockwise) and
    interior (counter-clockwise) ring, as closed polylines.

    Args:
        polygons (Sequence): shapely polygons (2D or 3D; where the union
            creates a vertex, GEOS interpolates its z).

    Returns:
        list[ndarray]: closed rings (V, D), first point repeated last.
    """
    out = []
    for polygon in polygon_parts(shapely.union_all(list(polygons))):
        polygon = orient(polygon, -1.0)
        for ring in [polygon.exterior, *polygon.interiors]:
            out.append(np.asarray(ring.coords))
    return out
