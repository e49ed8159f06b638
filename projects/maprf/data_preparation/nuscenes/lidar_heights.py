"""Vertex heights of the (2D) nuScenes map from a frame's LiDAR returns.

The nuScenes map is flat (2D) and the ego poses have z = 0, so the GT's
heights come from the LiDAR, per frame, in the frame's ego frame (x
forward, y left, z up, the rear axle's centre on the ground, so the road
is near z = 0; the ``LIDAR_TOP`` sensor is 1.84 m above it):

1. The frame's sweeps are moved into its ego frame; the returns within
   the perception range grown by 2 m are kept, those inside the
   vehicle's own footprint (:data:`EGO_BOX`) dropped.
2. A ground plane ``z = a x + b y + c`` is fitted to the lowest returns:
   per 2 m cell the 10th-percentile height, then least squares over the
   cells, refitted three times without the cells more than 0.3 m off
   (cars, walls and hedges leave few cells that low). The returns within
   0.5 m of the plane are the ground returns.
3. A vertex's height is a low percentile (default the 20th: the road, not
   a curb's top, a car's bumper or noise) of the ground returns within
   ``radius`` of it in XY (the nearest 64), when there are at least 3,
   but at most 0.1 m above the local ground (the plane plus the lowest
   offset from it of the 2 m cells within 3 x 3 cells): where the ground
   itself is hidden (behind a barrier, under a truck) the returns near a
   vertex lie on the obstacle.
4. A vertex without enough returns (occluded, or beyond the sweep's
   reach) takes the plane's height plus the plane offset interpolated
   along its polyline (arc length, XY) from the vertices that have
   returns, held constant past the ends (around a closed ring,
   periodically, so that it stays closed); a polyline with none gets the
   plane's height; with no plane (fewer than 3 cells of returns), z = 0,
   the ego's ground level.
"""
from typing import Optional

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

__all__ = ['EGO_BOX', 'SOURCES', 'load_sweep', 'sweep_points',
           'fit_ground_plane', 'GroundHeights']

#: x_min, y_min, x_max, y_max of the vehicle's own footprint (a Renault
#: Zoe, 4.1 x 1.7 m, about its rear axle, plus margin), ego frame, metres.
EGO_BOX = (-1.0, -1.1, 3.5, 1.1)
#: How a vertex's height was found, in order of preference.
SOURCES = ('lidar', 'interpolated', 'plane', 'flat')

_CELL = 2.0
_CELL_PERCENTILE = 10.0
_PLANE_TOLERANCE = 0.3
_GROUND_BAND = 0.5
_MIN_RETURNS = 3
_NEIGHBOURS = 64
_MAX_ABOVE = 0.1


def load_sweep(path: str) -> np.ndarray:
    """The points of a ``.pcd.bin`` sweep (float32 x, y, z, intensity,
    ring index per return).

    Args:
        path (str): the file.

    Returns:
        ndarray: (N, 3) float64 x, y, z, LiDAR frame, metres.
    """
    data = np.fromfile(path, dtype=np.float32)
    if data.size == 0 or data.size % 5:
        raise ValueError(f'{path}: not a nuScenes LiDAR sweep (float32 x, '
                         f'y, z, intensity, ring per return; {data.size} '
                         'values)')
    return data.reshape(-1, 5)[:, :3].astype(np.float64)


def sweep_points(sweeps, box) -> np.ndarray:
    """A frame's sweeps, joined in its ego frame: the returns inside an XY
    box, the vehicle's own dropped.

    Args:
        sweeps (Sequence[tuple]): (path, (4, 4) LiDAR to ego) per sweep.
        box (Sequence[float]): x_min, y_min, x_max, y_max of the returns
            kept, ego frame, metres.

    Returns:
        ndarray: (N, 3) ego frame, metres.
    """
    out = []
    for path, lidar2ego in sweeps:
        points = load_sweep(path) @ lidar2ego[:3, :3].T + lidar2ego[:3, 3]
        out.append(points)
    points = np.concatenate(out) if out else np.zeros((0, 3))
    x0, y0, x1, y1 = EGO_BOX
    own = ((points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0)
           & (points[:, 1] < y1))
    inside = ((points[:, 0] >= box[0]) & (points[:, 0] <= box[2]) &
              (points[:, 1] >= box[1]) & (points[:, 1] <= box[3]))
    return points[inside & ~own & np.isfinite(points).all(1)]


def _cell_lows(points):
    """Per 2 m cell with >= 3 returns: centre x, y and low height."""
    cells = np.floor(points[:, :2] / _CELL).astype(np.int64)
    order = np.lexsort((points[:, 2], cells[:, 1], cells[:, 0]))
    cells, z = cells[order], points[order, 2]
    new = np.ones(len(cells), bool)
    new[1:] = (cells[1:] != cells[:-1]).any(1)
    starts = np.flatnonzero(new)
    counts = np.diff(np.append(starts, len(cells)))
    keep = counts >= 3
    starts, counts = starts[keep], counts[keep]
    low = z[starts + np.floor((counts - 1) * _CELL_PERCENTILE / 100).astype(
        np.int64)]
    centres = (cells[starts] + 0.5) * _CELL
    return centres, low


def fit_ground_plane(points: np.ndarray) -> Optional[np.ndarray]:
    """A robust ground plane (step 2 of the module docstring).

    Args:
        points (ndarray): (N, 3) returns, ego frame, metres.

    Returns:
        ndarray or None: (3,) a, b, c of ``z = a x + b y + c``; None with
        fewer than 3 cells of returns.
    """
    if len(points) < 3:
        return None
    xy, z = _cell_lows(points)
    keep = np.abs(z - np.median(z)) < 1.0 if len(z) else np.zeros(0, bool)
    coef = None
    for _ in range(4):
        if keep.sum() < 3:
            return coef
        A = np.column_stack([xy[keep], np.ones(keep.sum())])
        coef = np.linalg.lstsq(A, z[keep], rcond=None)[0]
        residual = z - np.column_stack([xy, np.ones(len(z))]) @ coef
        keep = np.abs(residual) < _PLANE_TOLERANCE
    return coef


class GroundHeights:
    """Ground heights of one frame, from its LiDAR returns (module
    docstring).

    Args:
        points (ndarray): (N, 3) the frame's returns, ego frame, metres
            (:func:`sweep_points`).
        radius (float): a vertex uses the ground returns this close in XY,
            metres.
        percentile (float): the height of a vertex is this percentile of
            those returns' heights.
    """

    def __init__(self, points: np.ndarray, radius: float = 1.0,
                 percentile: float = 20.0):
        self.radius = radius
        self.percentile = percentile
        self.plane = fit_ground_plane(points)
        if self.plane is not None:
            ground = np.abs(points[:, 2] - self.plane_z(points)) < \
                _GROUND_BAND
            points = points[ground]
        self.ground = points
        self.tree = cKDTree(points[:, :2]) if len(points) else None
        self._local_ground(points)

    def _local_ground(self, points):
        """Per 2 m cell, the lowest cell low within 3 x 3 cells, as an
        offset from the plane (+inf where there is none)."""
        self.origin, self.local = np.zeros(2, np.int64), np.full((1, 1),
                                                                 np.inf)
        if len(points) < 3:
            return
        centres, low = _cell_lows(points)
        if not len(low):
            return
        cells = np.floor(centres / _CELL).astype(np.int64)
        self.origin = cells.min(0) - 1
        grid = np.full(tuple(cells.max(0) - self.origin + 2), np.inf)
        grid[tuple((cells - self.origin).T)] = low - self.plane_z(centres)
        self.local = ndimage.minimum_filter(grid, size=3, mode='nearest')

    def local_z(self, xy: np.ndarray) -> np.ndarray:
        """The local ground: the plane plus the lowest offset from it of
        the 2 m cells around (3 x 3 cells; step 3 of the module
        docstring).

        Args:
            xy (ndarray): (V, 2+) points, ego frame, metres.

        Returns:
            ndarray: (V,) metres, +inf where no cell around has returns.
        """
        cells = np.floor(xy[:, :2] / _CELL).astype(np.int64) - self.origin
        inside = ((cells >= 0) & (cells < self.local.shape)).all(1)
        offset = np.full(len(xy), np.inf)
        offset[inside] = self.local[tuple(cells[inside].T)]
        return self.plane_z(xy) + offset

    def plane_z(self, xy: np.ndarray) -> np.ndarray:
        """The ground plane's height (0 without a plane).

        Args:
            xy (ndarray): (V, 2+) points, ego frame, metres.

        Returns:
            ndarray: (V,) metres.
        """
        if self.plane is None:
            return np.zeros(len(xy))
        return xy[:, 0] * self.plane[0] + xy[:, 1] * self.plane[1] + \
            self.plane[2]

    def at(self, xy: np.ndarray):
        """Heights of the vertices that have ground returns near them.

        Args:
            xy (ndarray): (V, 2+) vertices, ego frame, metres.

        Returns:
            tuple: ``z`` (V,) metres (NaN where ``found`` is False) and
            ``found`` (V,) bool.
        """
        z = np.full(len(xy), np.nan)
        if self.tree is None or not len(xy):
            return z, np.zeros(len(xy), bool)
        k = min(_NEIGHBOURS, len(self.ground))
        dist, index = self.tree.query(xy[:, :2], k=k,
                                      distance_upper_bound=self.radius)
        dist, index = dist.reshape(len(xy), k), index.reshape(len(xy), k)
        near = np.isfinite(dist)
        found = near.sum(1) >= _MIN_RETURNS
        heights = np.where(near, self.ground[np.minimum(
            index, len(self.ground) - 1), 2], np.nan)
        if found.any():
            z[found] = np.nanpercentile(heights[found], self.percentile,
                                        axis=1)
            z[found] = np.minimum(z[found],
                                  self.local_z(xy[found]) + _MAX_ABOVE)
        return z, found

    def polyline(self, points: np.ndarray):
        """A polyline with its heights replaced (steps 3 and 4).

        Args:
            points (ndarray): (V, 3) vertices, ego frame, metres (z is
                ignored).

        Returns:
            tuple: the polyline (V, 3) and its vertices' sources, (V,)
            indices into :data:`SOURCES`.
        """
        z, found = self.at(points)
        plane = self.plane_z(points)
        source = np.zeros(len(points), np.int64)
        if found.all():
            pass
        elif found.any():
            step = np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1)
            s = np.concatenate([[0.0], np.cumsum(step)])
            # around a closed ring the offset is periodic: it stays closed
            closed = len(points) > 2 and np.allclose(points[0, :2],
                                                     points[-1, :2])
            offset = np.interp(s, s[found], z[found] - plane[found],
                               period=s[-1] if closed else None)
            z = np.where(found, z, plane + offset)
            source[~found] = 1
        else:
            z = plane
            source[:] = 2 if self.plane is not None else 3
        out = np.array(points, dtype=np.float64)
        out[:, 2] = z
        return out, source
