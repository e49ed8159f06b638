"""Label noise for robustness studies: what an imperfect annotator does to
a camera's 2D labels, drawn per frame and camera from a seed (the same
noisy labels for every reader of the dataset, in every process).

In this order, per instance of a camera's labels:

- ``drop``: the instance is missing (probability);
- ``split``: the instance is labelled as two (probability): its pixels
  beyond a cut across their principal axis (at a uniform 30 to 70 % of
  their extent) get a new id, unique in the scene;
- ``flip``: the instance has another class (probability, uniform over the
  others);
- ``jitter``: the labels are displaced by a smooth random field, its
  nodes (:data:`JITTER_NODES` across the labels' longer side)
  ``N(0, jitter^2)`` label pixels along x and along y, interpolated
  bilinearly in between (boundaries shift, lines bend).
"""
import zlib
from dataclasses import dataclass, fields
from typing import Optional

import cv2
import numpy as np

from ..structures import MAX_INSTANCE, NO_CLASS, NO_INSTANCE

__all__ = ['JITTER_NODES', 'Labels2DNoise']

#: Nodes of the jitter field across the labels' longer side.
JITTER_NODES = 8


@dataclass(frozen=True)
class Labels2DNoise:
    """Settings of the 2D-label noise (all off by default).

    Attributes:
        jitter (float): standard deviation of the boundary displacement,
            label pixels.
        drop (float): probability that an instance is missing from a
            camera's labels.
        flip (float): probability that an instance has another class.
        split (float): probability that an instance is split in two.
        seed (int): the noise's seed (with the frame and the camera).
    """

    jitter: float = 0.0
    drop: float = 0.0
    flip: float = 0.0
    split: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for name in ('drop', 'flip', 'split'):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f'labels2d_noise.{name} is a probability, '
                                 f'got {getattr(self, name)}')
        if self.jitter < 0:
            raise ValueError(f'labels2d_noise.jitter must be >= 0, got '
                             f'{self.jitter}')

    @classmethod
    def from_dict(cls, settings: Optional[dict]) -> 'Labels2DNoise':
        """The noise of a config's ``labels2d_noise`` (None: none).

        Raises:
            ValueError: an unknown key or a bad value.
        """
        settings = dict(settings or {})
        unknown = sorted(set(settings) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f'labels2d_noise: unknown settings {unknown} '
                             f'(known: {[f.name for f in fields(cls)]})')
        return cls(**settings)

    def __bool__(self) -> bool:
        return any((self.jitter, self.drop, self.flip, self.split))

    def apply(self, semantic: np.ndarray, instance: np.ndarray,
              num_classes: int, token: str, camera: int,
              slot: int) -> tuple:
        """A camera's noisy labels (new arrays).

        Args:
            semantic (ndarray): (H, W) uint8 class ids, 255 none.
            instance (ndarray): (H, W) int32 instance ids, 0 none (at most
                ``MAX_INSTANCE``).
            num_classes (int): class ids run from 0 to num_classes - 1.
            token (str): the frame's token (with ``camera``, the draw).
            camera (int): the camera's index in the frame.
            slot (int): this camera's index among all cameras of the scene
                (frame index x cameras + camera), for the split ids.

        Returns:
            tuple: ``semantic`` (H, W) uint8 and ``instance`` (H, W)
            int32; split ids are ``id + (MAX_INSTANCE + 1) * (slot + 1)``.
        """
        rng = np.random.default_rng(
            [self.seed, zlib.crc32(token.encode()), camera])
        semantic, instance = semantic.copy(), instance.astype(np.int32)
        ids = np.unique(instance[instance != NO_INSTANCE])
        gone = ids[rng.random(len(ids)) < self.drop]
        removed = np.isin(instance, gone)
        semantic[removed], instance[removed] = NO_CLASS, NO_INSTANCE
        ids = np.setdiff1d(ids, gone)
        for i in ids[rng.random(len(ids)) < self.split]:
            _split(instance, i, i + (MAX_INSTANCE + 1) * (slot + 1), rng)
        flipped = ids[rng.random(len(ids)) < self.flip]
        shift = rng.integers(1, num_classes, len(flipped))
        for i, step in zip(flipped, shift):
            mine = instance % (MAX_INSTANCE + 1) == i  # and its split part
            semantic[mine] = (semantic[mine].astype(np.int64) + step) \
                % num_classes
        if self.jitter:
            semantic, instance = _displace(semantic, instance, self.jitter,
                                           rng)
        return semantic, instance


def _split(instance: np.ndarray, old: int, new: int, rng) -> None:
    """Gives the pixels of ``old`` beyond a random cut across their
    principal axis the id ``new`` (in place)."""
    if new > np.iinfo(np.int32).max:
        raise ValueError(f'labels2d_noise.split: instance id {new} does '
                         'not fit 32 bits (too many cameras in a scene)')
    rows, cols = np.nonzero(instance == old)
    if len(rows) < 2:
        return
    xy = np.stack([cols, rows], 1).astype(np.float64)
    xy -= xy.mean(0)
    axis = np.linalg.svd(xy, full_matrices=False)[2][0]
    along = xy @ axis
    cut = np.quantile(along, rng.uniform(0.3, 0.7))
    far = along > cut
    instance[rows[far], cols[far]] = new


def _displace(semantic, instance, jitter, rng):
    """Labels moved by a smooth random field (nearest pixels)."""
    height, width = semantic.shape
    step = max(height, width) / JITTER_NODES
    nodes = (int(np.ceil(height / step)) + 1, int(np.ceil(width / step)) + 1)
    field = rng.normal(0.0, jitter, (2, *nodes)).astype(np.float32)
    dx, dy = (cv2.resize(f, (width, height), interpolation=cv2.INTER_LINEAR)
              for f in field)
    rows, cols = np.mgrid[0:height, 0:width]
    src_x = np.clip(np.round(cols - dx), 0, width - 1).astype(np.int64)
    src_y = np.clip(np.round(rows - dy), 0, height - 1).astype(np.int64)
    return semantic[src_y, src_x], instance[src_y, src_x]
