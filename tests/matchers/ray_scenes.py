"""Constructed scenes for the matcher tests: elements and the labelled rays
of cameras that see them exactly (rays through dense points of each
element)."""
import numpy as np

from projects.maprf.structures import LabelledRays, resample_polylines

CAMERA = np.array([0.0, 0.0, 1.5])


def element_rays(polyline, instance, label, camera=CAMERA, dense=191):
    """Rays from ``camera`` through ``dense`` points along a polyline
    (every tenth of them is a point of its 20-point resampling)."""
    points = resample_polylines([np.asarray(polyline, float)], dense)[0]
    directions = points - camera
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    count = len(points)
    return LabelledRays(np.repeat(camera[None], count, 0), directions,
                        np.full(count, label), np.full(count, instance),
                        np.zeros(count), np.zeros((count, 2)),
                        np.zeros(count), ['s/000'])


def element_points(polyline, num_points=20, dense=191):
    """The element's P points, lying on its rays (see element_rays)."""
    points = resample_polylines([np.asarray(polyline, float)], dense)[0]
    return points[::(dense - 1) // (num_points - 1)]


DIVIDER = [[5.0, 2.0, 0.0], [25.0, 2.0, 0.0]]
BOUNDARY = [[4.0, -6.0, 0.0], [16.0, -7.0, 0.2], [28.0, -9.0, 0.4]]
CROSSING = [[12.0, -4.0, 0.0], [12.0, 4.0, 0.0], [15.0, 4.0, 0.0],
            [15.0, -4.0, 0.0], [12.0, -4.0, 0.0]]
