"""How much a second viewpoint says about a line's position: the angle
between the two planes through a line segment and each camera centre.

A 2D label of a thin line tells its plane through the camera centre, not
its depth in that plane; a second centre gives a second plane, and the
line lies on their intersection. The angle between them measures how well
the two fix it: 0 when the second centre lies in the first plane (e.g. a
camera driving straight along a straight divider), where the labels of
both views leave the depth free.
"""
import numpy as np

__all__ = ['segment_plane_angles']


def segment_plane_angles(starts: np.ndarray, ends: np.ndarray,
                         centre_a: np.ndarray,
                         centre_b: np.ndarray) -> np.ndarray:
    """The angle between the planes through each segment and each of two
    camera centres.

    Args:
        starts (ndarray): (S, 3) segment starts, metres.
        ends (ndarray): (S, 3) segment ends, metres (same frame).
        centre_a (ndarray): (3,) the first camera centre.
        centre_b (ndarray): (3,) the second camera centre.

    Returns:
        ndarray: (S,) degrees in [0, 90] (each plane through the segment's
        line and its middle's direction from the centre; NaN for a
        zero-length segment or a centre on the segment's line).
    """
    direction = ends - starts
    middle = (starts + ends) / 2
    normals = [np.cross(middle - np.asarray(c, np.float64), direction)
               for c in (centre_a, centre_b)]
    norms = [np.linalg.norm(n, axis=-1) for n in normals]
    with np.errstate(invalid='ignore', divide='ignore'):
        cosine = np.abs((normals[0] * normals[1]).sum(-1)) / (
            norms[0] * norms[1])
    return np.degrees(np.arccos(np.clip(cosine, 0.0, 1.0)))
