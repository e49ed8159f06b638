"""GT map elements of a nuScenes scene from the map expansion (2D).

``ROOT/maps/expansion/<location>.json`` (the nuScenes map expansion, read
as JSON) holds ``node`` (x, y, global frame, metres), ``line`` (node
tokens), ``polygon`` (exterior node tokens and holes) and the layers that
refer to them. After MapTR's nuScenes converter
(``tools/maptrv2/custom_nusc_map_converter.py``, ``VectorizedLocalMap``),
per scene rather than per frame, so that an element keeps one instance id
in every frame of the scene:

- ``divider`` (0): every ``road_divider`` and ``lane_divider`` line, one
  element each (not merged, as in MapTR).
- ``ped_crossing`` (1): the ``ped_crossing`` polygons, those that overlap
  merged (union, as in MapTR), as closed exterior rings
  (counter-clockwise, as the Argoverse 2 converter writes them).
- ``boundary`` (2): the outline of the union of the ``road_segment`` and
  ``lane`` polygons: every exterior ring (clockwise) and interior ring
  (counter-clockwise).

A scene uses the records that reach into its region (the bounding box of
its ego positions grown by the perception range's half-diagonal), whole:
the union is taken before any clipping, so no cut creates a boundary.
Points are 2D in the map; z is 0 here (the ego poses have z = 0) and is
replaced per frame by heights from the LiDAR (:mod:`.lidar_heights`).
Polygons are made valid (MapTR skips invalid ones).
"""
import os.path as osp
from dataclasses import dataclass
from typing import Dict, List, Sequence

import numpy as np
import shapely
from shapely.geometry.polygon import orient

from ...structures import line_parts, polygon_parts, union_rings
from ...utils import read_json
from ..converters import WorldElement

__all__ = ['LINE_LAYERS', 'CROSSING_LAYER', 'AREA_LAYERS', 'MapExpansion',
           'expansion_path', 'load_map_expansion', 'scene_region',
           'scene_map_elements']

#: Layers of line records (``line_token``): the dividers.
LINE_LAYERS = ('road_divider', 'lane_divider')
#: The layer of crossing polygons (``polygon_token``).
CROSSING_LAYER = 'ped_crossing'
#: Layers whose polygons' union is outlined by the boundaries.
AREA_LAYERS = ('road_segment', 'lane')


@dataclass
class MapExpansion:
    """The geometries of one location's map layers, global frame, 2D.

    Attributes:
        path (str): the expansion file.
        geometries (dict): layer -> list of shapely geometries (lines for
            :data:`LINE_LAYERS`, polygons otherwise).
        trees (dict): layer -> an STRtree over that list.
    """

    path: str
    geometries: Dict[str, list]
    trees: Dict[str, shapely.STRtree]

    def query(self, layer: str, region) -> list:
        """The geometries of a layer that intersect a region.

        Args:
            layer (str): a layer name.
            region: a shapely geometry, global frame.

        Returns:
            list: shapely geometries, whole (not clipped).
        """
        index = self.trees[layer].query(region, predicate='intersects')
        return [self.geometries[layer][i] for i in sorted(index)]


def expansion_path(root: str, location: str) -> str:
    """``ROOT/maps/expansion/<location>.json``.

    Args:
        root (str): the dataset root.
        location (str): e.g. ``'singapore-onenorth'``.

    Returns:
        str: the file's path.
    """
    return osp.join(root, 'maps', 'expansion', f'{location}.json')


def _parse(spec):
    """Layer name -> geometries of the expansion JSON ``spec``."""
    nodes = {n['token']: (float(n['x']), float(n['y']))
             for n in spec['node']}
    lines = {r['token']: r['node_tokens'] for r in spec['line']}
    polygons = {r['token']: r for r in spec['polygon']}

    def coords(tokens):
        return [nodes[t] for t in tokens]

    out = {}
    for layer in LINE_LAYERS:
        out[layer] = []
        for record in spec[layer]:
            points = coords(lines[record['line_token']])
            if len(points) >= 2:
                out[layer] += line_parts(shapely.LineString(points))
    for layer in (CROSSING_LAYER, ) + AREA_LAYERS:
        out[layer] = []
        for record in spec[layer]:
            polygon = polygons[record['polygon_token']]
            exterior = coords(polygon['exterior_node_tokens'])
            holes = [coords(h['node_tokens']) for h in polygon['holes']]
            if len(exterior) >= 3:
                out[layer] += polygon_parts(shapely.Polygon(
                    exterior, [h for h in holes if len(h) >= 3]))
    return out


def load_map_expansion(root: str, location: str) -> MapExpansion:
    """Reads the map expansion of one location.

    Args:
        root (str): the dataset root.
        location (str): the log's location, e.g. ``'boston-seaport'``.

    Returns:
        MapExpansion
    """
    path = expansion_path(root, location)
    if not osp.isfile(path):
        raise FileNotFoundError(
            f'map expansion file not found: {path} (download the nuScenes '
            "map expansion and unpack it into ROOT/maps/expansion/)")
    spec = read_json(path, 'map expansion')
    layers = ('node', 'line', 'polygon') + LINE_LAYERS + (
        CROSSING_LAYER, ) + AREA_LAYERS
    if not isinstance(spec, dict) or any(k not in spec for k in layers):
        raise ValueError(f'{path}: a map expansion needs the layers '
                         f'{list(layers)}')
    try:
        geometries = _parse(spec)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f'{path}: a record is malformed or names a '
                         f'missing node, line or polygon '
                         f'({type(e).__name__}: {e})') from None
    trees = {k: shapely.STRtree(v) for k, v in geometries.items()}
    return MapExpansion(path, geometries, trees)


def scene_region(ego2global: np.ndarray, pc_range: Sequence[float],
                 margin: float = 1.0):
    """The part of the map any frame of a scene can see.

    Args:
        ego2global (ndarray): (T, 4, 4) the frames' poses.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, ego frame, metres.
        margin (float): extra border, metres.

    Returns:
        shapely Polygon: the box around the ego positions grown by the
        range's half-diagonal and ``margin``, global frame.
    """
    reach = float(np.hypot(max(abs(pc_range[0]), abs(pc_range[3])),
                           max(abs(pc_range[1]), abs(pc_range[4])))) + margin
    xy = np.asarray(ego2global)[:, :2, 3]
    return shapely.box(*(xy.min(0) - reach), *(xy.max(0) + reach))


def scene_map_elements(expansion: MapExpansion, region) -> List[WorldElement]:
    """The GT map elements of a scene, with instance ids 1..N.

    Args:
        expansion (MapExpansion): the location's map.
        region: shapely geometry, the scene's region (:func:`scene_region`).

    Returns:
        list[WorldElement]: dividers, then crossings, then boundaries;
        points (V, 3) global frame, metres, z = 0.
    """
    polylines = [(0, np.asarray(g.coords)) for layer in LINE_LAYERS
                 for g in expansion.query(layer, region)]
    crossings = shapely.union_all(expansion.query(CROSSING_LAYER, region))
    polylines += [(1, np.asarray(orient(p, 1.0).exterior.coords))
                  for p in polygon_parts(crossings)]
    areas = [p for layer in AREA_LAYERS
             for p in expansion.query(layer, region)]
    polylines += [(2, ring) for ring in union_rings(areas)]
    elements = []
    for label, xy in polylines:
        points = np.zeros((len(xy), 3))
        points[:, :2] = xy[:, :2]
        elements.append(WorldElement(len(elements) + 1, label, points))
    return elements
