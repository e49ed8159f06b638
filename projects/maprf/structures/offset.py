"""Sideways offsets of dense polylines."""
import numpy as np

__all__ = ['offset_polyline']


def offset_polyline(points: np.ndarray, offset: float) -> np.ndarray:
    """Moves each vertex of a dense polyline along its left normal.

    The normal comes from the central-difference tangent, so the result
    keeps the vertex count and has no self-intersections for offsets
    smaller than the curve's radius (no joins are built: meant for densely
    sampled, smooth lines such as lane centre lines).

    Args:
        points (ndarray): (V, 2) polyline, XY, metres.
        offset (float): distance, metres; positive to the left.

    Returns:
        ndarray: (V, 2) the offset polyline.
    """
    tangent = np.gradient(np.asarray(points, np.float64), axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True),
                          1e-12)
    return points + offset * np.stack([-tangent[:, 1], tangent[:, 0]], 1)
