"""MapElements: the map elements of one frame, as fixed-size arrays."""
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .resample import resample_polylines

__all__ = ['MAP_CLASSES', 'MapElements']

#: Map element classes, in label-id order.
MAP_CLASSES = ('divider', 'ped_crossing', 'boundary')


@dataclass
class MapElements:
    """Map elements of one frame: a class and a polyline each.

    Attributes:
        labels (ndarray): (N,) int64 class ids, indices into the class list
            (default :data:`MAP_CLASSES`).
        points (ndarray): (N, P, D) float, D = 2 (x, y) or 3 (x, y, z),
            ego frame, metres. Closed rings repeat their first point last.
        scores (ndarray, optional): (N,) float confidences, None for labels.
        instances (ndarray, optional): (N,) int64 scene-wide 2D instance id
            that each element labels (label sets whose generator knows it;
            :data:`NO_INSTANCE`, 0, where an element has none), None where
            no element has one.
    """

    labels: np.ndarray
    points: np.ndarray
    scores: Optional[np.ndarray] = None
    instances: Optional[np.ndarray] = None

    def __post_init__(self):
        self.labels = np.asarray(self.labels, dtype=np.int64).reshape(-1)
        self.points = np.asarray(self.points)
        if self.points.size == 0 and self.points.ndim != 3:
            self.points = self.points.reshape(0, 2, 3)
        if self.points.ndim != 3 or self.points.shape[-1] not in (2, 3):
            raise ValueError('points must have shape (N, P, 2|3), got '
                             f'{self.points.shape}')
        if len(self.points) != len(self.labels):
            raise ValueError(f'{len(self.labels)} labels for '
                             f'{len(self.points)} polylines')
        if self.scores is not None:
            self.scores = np.asarray(self.scores, dtype=np.float64).reshape(-1)
            if len(self.scores) != len(self.labels):
                raise ValueError(f'{len(self.scores)} scores for '
                                 f'{len(self.labels)} elements')
        if self.instances is not None:
            self.instances = np.asarray(self.instances,
                                        dtype=np.int64).reshape(-1)
            if len(self.instances) != len(self.labels):
                raise ValueError(f'{len(self.instances)} instance ids for '
                                 f'{len(self.labels)} elements')

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, index) -> 'MapElements':
        """Elements selected by an index array, slice or boolean mask."""
        return MapElements(
            self.labels[index], self.points[index],
            None if self.scores is None else self.scores[index],
            None if self.instances is None else self.instances[index])

    @property
    def num_points(self) -> int:
        """P, the points per element."""
        return self.points.shape[1]

    @property
    def dims(self) -> int:
        """D, 2 (BEV) or 3."""
        return self.points.shape[2]

    @property
    def closed(self) -> np.ndarray:
        """(N,) bool: True where the polyline is a closed ring (first point
        equal to the last, within 1e-6 m)."""
        return np.all(
            np.abs(self.points[:, 0] - self.points[:, -1]) <= 1e-6, axis=-1)

    @classmethod
    def empty(cls, num_points: int = 20, dims: int = 3,
              with_scores: bool = False,
              with_instances: bool = False) -> 'MapElements':
        """No elements, with the given point count and dimensions."""
        return cls(
            np.zeros(0, np.int64), np.zeros((0, num_points, dims)),
            np.zeros(0) if with_scores else None,
            np.zeros(0, np.int64) if with_instances else None)

    @classmethod
    def concatenate(cls, parts: Sequence['MapElements'], num_points: int,
                    dims: int = 3) -> 'MapElements':
        """The elements of several sets one after the other (P and D
        alike; scores and instance ids kept where every non-empty part has
        them)."""
        parts = [p for p in parts if len(p)]
        if not parts:
            return cls.empty(num_points, dims)

        def joined(key):
            values = [getattr(p, key) for p in parts]
            return (None if any(v is None for v in values) else
                    np.concatenate(values))

        return cls(np.concatenate([p.labels for p in parts]),
                   np.concatenate([p.points for p in parts]),
                   joined('scores'), joined('instances'))

    @classmethod
    def from_polylines(cls,
                       labels: Sequence[int],
                       polylines: Sequence[np.ndarray],
                       num_points: int,
                       scores: Optional[Sequence[float]] = None,
                       dims: int = 3,
                       instances: Optional[Sequence[int]] = None
                       ) -> 'MapElements':
        """Elements from polylines with any vertex counts, resampled to
        ``num_points`` equally spaced (XY arc length) points.

        Args:
            labels: N class ids.
            polylines: N arrays (V_i, D), V_i >= 2, ego frame, metres.
            num_points (int): P.
            scores: N confidences, or None.
            dims (int): D of an empty result.
            instances: N instance ids, or None.
        """
        if len(polylines) == 0:
            return cls.empty(num_points, dims, scores is not None,
                             instances is not None)
        return cls(labels, resample_polylines(polylines, num_points), scores,
                   instances)
