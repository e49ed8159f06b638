"""Containers of a rendered world: what the map looks like (a
:class:`MapDescription`), the rasters the renderer ray-casts
(:class:`WorldRaster`), and a scene with its map elements
(:class:`SceneWorld`; the elements are the converters' kit's
:class:`WorldElement`)."""
from dataclasses import dataclass, field
from typing import List

import numpy as np

from ..converters import WorldElement

__all__ = ['Marking', 'MapDescription', 'WorldRaster', 'SceneWorld']


@dataclass
class Marking:
    """Paint along a polyline.

    Attributes:
        points (ndarray): (V, 2) centre line of the paint, world frame, m.
        colour (str): 'white' or 'yellow'.
        pattern (str): 'solid', 'dashed' or 'double' (two solid lines 0.3 m
            apart about ``points``).
        width (float): paint width, metres.
    """

    points: np.ndarray
    colour: str = 'white'
    pattern: str = 'solid'
    width: float = 0.15


@dataclass
class MapDescription:
    """What to paint: areas as shapely geometries and paint, world frame.

    Attributes:
        road: shapely (Multi)Polygon, the drivable area (asphalt).
        sidewalk: shapely (Multi)Polygon raised by the curb height, or None.
        markings (list[Marking]): lane markings.
        crossings (list[tuple]): zebra crossings as (corners (4, 2) of a
            quadrilateral, stripe direction (2,) unit vector: the bars run
            along it, clipped to the quadrilateral and the road).
        curb_height (float): sidewalk height above the road, metres.
    """

    road: object
    sidewalk: object = None
    markings: List[Marking] = field(default_factory=list)
    crossings: list = field(default_factory=list)
    curb_height: float = 0.15


@dataclass
class WorldRaster:
    """Rasters of the world's surface, cell centres at
    ``origin + (column, row) * resolution`` (x along columns, y along rows).

    Attributes:
        height (ndarray): (H, W) float32 surface height (curbs included),
            world frame, metres.
        albedo (ndarray): (H, W, 3) float32 surface colour in [0, 1].
        origin (ndarray): (2,) x, y of cell (0, 0), metres.
        resolution (float): metres per cell.
    """

    height: np.ndarray
    albedo: np.ndarray
    origin: np.ndarray
    resolution: float


@dataclass
class SceneWorld:
    """Everything the renderer and the label maker need for one scene.

    Attributes:
        raster (WorldRaster): the surface.
        elements (list[WorldElement]): the map elements.
        vehicles (ndarray): (K, 7) boxes: centre x, y, z, length, width,
            height, yaw, world frame.
        vehicle_colours (ndarray): (K, 3) float32 in [0, 1].
        appearance (dict): ``gain`` (3,) exposure and white balance,
            ``sky_horizon`` and ``sky_zenith`` (3,) colours, ``sun`` (3,)
            unit direction towards the sun.
    """

    raster: WorldRaster
    elements: List[WorldElement]
    vehicles: np.ndarray
    vehicle_colours: np.ndarray
    appearance: dict
