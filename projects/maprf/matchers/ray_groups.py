"""Ray groups: the labelled rays of a frame gathered by 2D instance (the
paper's semantic ray groups R_m of Map-to-Ray Matching), and the distance
of points from rays."""
from dataclasses import dataclass

import numpy as np

from ..structures import LabelledRays

__all__ = ['RayGroups', 'paired_point_ray_distances', 'point_ray_distances']


@dataclass
class RayGroups:
    """G groups of at most R rays each, padded.

    Attributes:
        instances (ndarray): (G,) int64 2D instance ids, ascending.
        labels (ndarray): (G,) int64 each group's class (the majority of
            its rays').
        origins (ndarray): (G, R, 3) float64 ray origins, ego frame,
            metres.
        directions (ndarray): (G, R, 3) float64 unit directions.
        valid (ndarray): (G, R) bool, False on padding.
    """

    instances: np.ndarray
    labels: np.ndarray
    origins: np.ndarray
    directions: np.ndarray
    valid: np.ndarray

    def __len__(self) -> int:
        return len(self.instances)

    @classmethod
    def from_rays(cls, rays: LabelledRays, max_rays: int = 64,
                  frame: int = 0) -> 'RayGroups':
        """The groups of one frame's labelled rays.

        Each group keeps at most ``max_rays`` of its rays, evenly spaced in
        the rays' stored order (camera by camera, row-major: so spread
        along the element's image).

        Args:
            rays (LabelledRays): labelled rays (their ego frame).
            max_rays (int): R, rays kept per group.
            frame (int): the rays' ``frames`` index to group (0: the
                reference frame).
        """
        rays = rays.select(rays.frames == frame)
        order = np.argsort(rays.instances, kind='stable')
        instances, starts, counts = np.unique(
            rays.instances[order], return_index=True, return_counts=True)
        kept = np.minimum(counts, max_rays)
        slot = np.arange(max_rays)[None]
        valid = slot < kept[:, None]
        # slot k of a group of c rays keeping n: its ray floor(k * c / n)
        step = np.where(valid, slot * counts[:, None] //
                        np.maximum(kept, 1)[:, None], 0)
        take = order[starts[:, None] + step]
        votes = np.zeros((len(instances), rays.classes.max(initial=0) + 1),
                         np.int64)
        np.add.at(votes, (np.repeat(np.arange(len(instances)), counts),
                          rays.classes[order]), 1)
        labels = votes.argmax(axis=1)
        return cls(instances, labels, rays.origins[take],
                   rays.directions[take], valid)


def _half_ray_l1(points: np.ndarray, origins: np.ndarray,
                 directions: np.ndarray) -> np.ndarray:
    """(..., 3) points and ray origins (metres, one frame) and the rays'
    unit directions, broadcast -> (...) L1 distances to the half-rays,
    metres.

    Computed component by component into preallocated arrays: numpy's
    reductions over a last axis of 3 and its (..., 3) temporaries were
    most of a frame's matching time (6 times slower on a frame's
    (N, G, R, P) cost, with the same result)."""
    offsets = [np.subtract(points[..., k], origins[..., k]) for k in range(3)]
    along = offsets[0] * directions[..., 0]
    scratch = np.empty_like(along)
    for k in (1, 2):
        along += np.multiply(offsets[k], directions[..., k], out=scratch)
    np.maximum(along, 0.0, out=along)
    total = np.zeros_like(along)
    for k in range(3):
        np.multiply(along, directions[..., k], out=scratch)
        total += np.abs(np.subtract(offsets[k], scratch, out=scratch),
                        out=scratch)
    return total


def point_ray_distances(points: np.ndarray, origins: np.ndarray,
                        directions: np.ndarray) -> np.ndarray:
    """L1 distance between points and their projections onto half-rays
    (only the part in front of the camera: a point behind it is compared
    with the ray's origin).

    Args:
        points (ndarray): (N, P, 3) points, metres.
        origins (ndarray): (G, R, 3) ray origins, same frame.
        directions (ndarray): (G, R, 3) unit directions.

    Returns:
        ndarray: (N, G, R, P) L1 distances, metres.
    """
    return _half_ray_l1(points[:, None, None], origins[None, :, :, None],
                        directions[None, :, :, None])


def paired_point_ray_distances(points: np.ndarray, origins: np.ndarray,
                               directions: np.ndarray) -> np.ndarray:
    """As :func:`point_ray_distances`, but point set k only against ray set
    k.

    Args:
        points (ndarray): (K, P, 3) points, metres.
        origins (ndarray): (K, R, 3) ray origins, same frame.
        directions (ndarray): (K, R, 3) unit directions.

    Returns:
        ndarray: (K, R, P) L1 distances, metres.
    """
    return _half_ray_l1(points[:, None], origins[:, :, None],
                        directions[:, :, None])
