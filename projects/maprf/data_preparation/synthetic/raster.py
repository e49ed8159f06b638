"""Paints a :class:`MapDescription` and a height function into the rasters
the renderer ray-casts: surface height (curbs included) and albedo
(asphalt, paint, zebras, curbs, sidewalk, verge), with texture noise.
Zebra bars are clipped to their crossing's polygon (any quadrilateral).

Drawing goes through OpenCV's anti-aliased polygon and polyline fills
(sub-pixel precise, on uint8 canvases), so painting is vectorized: no
Python loop per cell.
"""
import cv2
import numpy as np
import shapely
import torch
import torch.nn.functional as F

from ...structures import offset_polyline
from .world import MapDescription, WorldRaster

__all__ = ['paint_world']

_SHIFT = 3  # OpenCV sub-pixel bits
PAINT = dict(white=(0.86, 0.86, 0.83), yellow=(0.86, 0.66, 0.16))


def _pixels(points, origin, resolution):
    """World XY (..., 2) -> fixed-point raster coordinates for OpenCV."""
    return np.round((np.asarray(points)[..., :2] - origin) / resolution *
                    (1 << _SHIFT)).astype(np.int32)


def _polygons(geometry):
    return [g for g in shapely.get_parts(geometry)
            if g.geom_type == 'Polygon' and not g.is_empty]


def _colour(value):
    """A colour (or grey level) in [0, 1] as the uint8 canvas needs it."""
    return tuple(int(round(255 * v)) for v in np.atleast_1d(value))


def _fill(image, geometry, value, origin, resolution):
    """Fills a shapely (multi)polygon, holes included, with ``value`` in
    [0, 1], anti-aliased (the canvas is uint8)."""
    rings = []
    for polygon in _polygons(geometry):
        rings.append(_pixels(np.asarray(polygon.exterior.coords), origin,
                             resolution))
        rings += [_pixels(np.asarray(r.coords), origin, resolution)
                  for r in polygon.interiors]
    if rings:
        cv2.fillPoly(image, rings, _colour(value), cv2.LINE_AA, _SHIFT)


def _noise(rng, shape, scales, amplitudes):
    """Multi-octave value noise (H, W) float32 around 0."""
    out = np.zeros(shape, np.float32)
    for scale, amplitude in zip(scales, amplitudes):
        small = rng.normal(size=(max(shape[0] // scale, 2),
                                 max(shape[1] // scale, 2)))
        out += amplitude * cv2.resize(small.astype(np.float32),
                                      (shape[1], shape[0]),
                                      interpolation=cv2.INTER_LINEAR)
    return out


def _dashes(points, on=3.0, off=6.0):
    """Dashes of a polyline: pieces of ``on`` metres every ``on + off``."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(seg)])
    starts = np.arange(0, s[-1], on + off)
    return [
        np.stack([np.interp(t, s, points[:, k]) for k in range(2)], axis=1)
        for t in (np.linspace(a, min(a + on, s[-1]), 4) for a in starts)
    ]


def _paint_markings(albedo, description, origin, resolution):
    strokes = {}
    for marking in description.markings:
        points = marking.points[:, :2]
        if marking.pattern == 'dashed':
            lines = _dashes(points)
        elif marking.pattern == 'double':
            lines = [offset_polyline(points, 0.15),
                     offset_polyline(points, -0.15)]
        else:
            lines = [points]
        key = (marking.colour, marking.width)
        strokes.setdefault(key, []).extend(
            _pixels(line, origin, resolution) for line in lines)
    for (colour, width), lines in strokes.items():
        thickness = max(int(round(width / resolution)), 1)
        cv2.polylines(albedo, lines, False, _colour(PAINT[colour]),
                      thickness, cv2.LINE_AA, _SHIFT)


def _paint_zebras(albedo, description, origin, resolution):
    """Zebra bars (0.5 m wide, every metre across the road, running along
    each crossing's stripe direction) clipped to the crossing's polygon and
    to the road; painted in a window around each crossing."""
    white = np.array(_colour(PAINT['white']), np.float32)
    for corners, along in description.crossings:
        corners = np.asarray(corners, np.float64)[:, :2]
        across = np.array([-along[1], along[0]])
        u, v = corners @ along, corners @ across
        a = np.arange(v.min() + 0.25, v.max() - 0.25, 1.0)[:, None] * across
        lo, hi = along * u.min(), along * u.max()
        bars = np.stack([a + lo, a + hi, a + hi + across * 0.5,
                         a + lo + across * 0.5], 1)  # (B, 4, 2)
        first = np.maximum(np.floor((corners.min(0) - origin) / resolution),
                           0).astype(int)
        last = np.minimum(np.ceil((corners.max(0) - origin) / resolution),
                          np.array(albedo.shape[1::-1]) - 1).astype(int)
        if (last < first).any():
            continue
        size = (last[1] - first[1] + 1, last[0] - first[0] + 1)
        corner = origin + first * resolution
        masks = np.zeros((3, *size), np.uint8)  # bars, crossing, road
        cv2.fillPoly(masks[0], list(_pixels(bars, corner, resolution)), 255,
                     cv2.LINE_AA, _SHIFT)
        cv2.fillPoly(masks[1], [_pixels(corners, corner, resolution)], 255,
                     cv2.LINE_AA, _SHIFT)
        _fill(masks[2], description.road, 1.0, corner, resolution)
        alpha = np.prod(masks / np.float32(255), axis=0)[..., None]
        window = albedo[first[1]:last[1] + 1, first[0]:last[0] + 1]
        window[:] = np.round(window * (1 - alpha) + white * alpha)


def _smooth_grid(height_fn, origin, resolution, height, width, coarse=5):
    """A smooth function on the raster's cells, evaluated every ``coarse``
    cells and interpolated bilinearly in between."""
    rows = -(-height // coarse) + 1
    cols = -(-width // coarse) + 1
    x = origin[0] + np.arange(cols) * coarse * resolution
    y = origin[1] + np.arange(rows) * coarse * resolution
    grid = torch.from_numpy(height_fn(*np.meshgrid(x, y)).astype(np.float32))
    fine = F.interpolate(grid[None, None],
                         size=((rows - 1) * coarse + 1,
                               (cols - 1) * coarse + 1),
                         mode='bilinear', align_corners=True)[0, 0]
    return fine[:height, :width].numpy()


def paint_world(rng: np.random.Generator, description: MapDescription,
                height_fn, bounds, resolution: float = 0.1):
    """Rasters of a world.

    Args:
        rng (Generator): the scene's random generator (textures, colours).
        description (MapDescription): roads, sidewalks, paint.
        height_fn (callable): road-level height z(x, y) (numpy arrays, world
            frame, metres).
        bounds (tuple): (x_min, y_min, x_max, y_max) world frame, metres.
        resolution (float): metres per cell.

    Returns:
        WorldRaster: curbs raised by ``description.curb_height``.
    """
    x_min, y_min, x_max, y_max = bounds
    origin = np.array([x_min, y_min], np.float64)
    width = int(np.ceil((x_max - x_min) / resolution)) + 1
    height = int(np.ceil((y_max - y_min) / resolution)) + 1
    base = _smooth_grid(height_fn, origin, resolution, height, width)
    verge = np.array(rng.choice([(0.24, 0.33, 0.14), (0.40, 0.35, 0.26),
                                 (0.32, 0.31, 0.22)]), np.float32)
    albedo = np.empty((height, width, 3), np.uint8)  # anti-aliased canvas
    albedo[:] = _colour(verge)
    mask = np.zeros((height, width), np.uint8)
    if description.sidewalk is not None:
        _fill(albedo, description.sidewalk, (0.58, 0.57, 0.55), origin,
              resolution)
        _fill(mask, description.sidewalk, 1.0, origin, resolution)
    asphalt = rng.uniform(0.17, 0.3)
    _fill(albedo, description.road, (asphalt, asphalt, asphalt * 1.03),
          origin, resolution)
    if description.curb_height > 0:  # outer curbs and islands' curbs
        rings = [ring for polygon in _polygons(description.road)
                 for ring in (polygon.exterior, *polygon.interiors)]
        cv2.polylines(
            albedo, [_pixels(np.asarray(r.coords), origin, resolution)
                     for r in rings], True, _colour((0.72, 0.71, 0.69)),
            max(int(round(0.2 / resolution)), 1), cv2.LINE_AA, _SHIFT)
    _paint_markings(albedo, description, origin, resolution)
    _paint_zebras(albedo, description, origin, resolution)
    texture = 1.0 + _noise(rng, (height, width), (2, 12, 60),
                           (0.06, 0.06, 0.05))
    albedo = np.clip(albedo / np.float32(255) * texture[..., None], 0, 1)
    surface = base + description.curb_height * (mask / np.float32(255))
    return WorldRaster(surface.astype(np.float32), albedo, origin,
                       resolution)
