"""LabelledRays: the rays of labelled pixels, the input of every ray-based
label generator and matcher (IPM, Map-to-Ray Matching, the MC-NeRF)."""
from dataclasses import dataclass, field, fields
from typing import List, Sequence

import numpy as np
import torch

from ..geometry import rays_from_pixels
from .labels2d import NO_CLASS, NO_INSTANCE

__all__ = ['LabelledRays']


@dataclass
class LabelledRays:
    """Rays through the labelled pixels (a class and an instance id) of
    one or more frames' cameras, all in one ego frame.

    Attributes:
        origins (ndarray): (M, 3) float64 ray origins (the camera centres),
            ego frame of the reference frame, metres.
        directions (ndarray): (M, 3) float64 unit directions, same frame.
        classes (ndarray): (M,) int64 class ids.
        instances (ndarray): (M,) int64 instance ids (scene-wide, > 0).
        cameras (ndarray): (M,) int64 index of the ray's camera in its
            frame's ``cams``.
        pixels (ndarray): (M, 2) int64 (u column, v row) of the ray's pixel
            in its camera's 2D labels.
        frames (ndarray): (M,) int64 index of the ray's frame in
            ``tokens``.
        tokens (list[str]): the frames' tokens; ``tokens[0]`` is the
            reference frame whose ego frame the rays are in.
    """

    origins: np.ndarray
    directions: np.ndarray
    classes: np.ndarray
    instances: np.ndarray
    cameras: np.ndarray
    pixels: np.ndarray
    frames: np.ndarray
    tokens: List[str] = field(default_factory=list)

    def __post_init__(self):
        self.origins = np.asarray(self.origins, np.float64).reshape(-1, 3)
        self.directions = np.asarray(self.directions,
                                     np.float64).reshape(-1, 3)
        for name in ('classes', 'instances', 'cameras', 'frames'):
            setattr(self, name,
                    np.asarray(getattr(self, name), np.int64).reshape(-1))
        self.pixels = np.asarray(self.pixels, np.int64).reshape(-1, 2)
        sizes = {len(getattr(self, f.name)) for f in fields(self)
                 if f.name != 'tokens'}
        if len(sizes) != 1:
            raise ValueError(f'LabelledRays fields differ in length: '
                             f'{sorted(sizes)}')

    def __len__(self) -> int:
        return len(self.classes)

    @classmethod
    def empty(cls, tokens: Sequence[str] = ()) -> 'LabelledRays':
        """No rays."""
        zeros = np.zeros(0, np.int64)
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), zeros, zeros, zeros,
                   np.zeros((0, 2), np.int64), zeros, list(tokens))

    @classmethod
    def from_sample(cls, sample: dict) -> 'LabelledRays':
        """The rays of every labelled pixel of a frame, in its ego frame.

        Args:
            sample (dict): the frame (sample contract, 2D labels loaded);
                each camera's rays use its ``label_K`` (the intrinsics of
                its 2D labels; ``K`` where the sample has none).

        Returns:
            LabelledRays: camera by camera, pixels in row-major order;
            ``tokens`` is ``[sample['token']]``.
        """
        parts = []
        for k, (cam, labels) in enumerate(zip(sample['cams'],
                                              sample['labels2d'])):
            semantic, instance = labels['semantic'], labels['instance']
            rows, cols = np.nonzero((semantic != NO_CLASS)
                                    & (instance != NO_INSTANCE))
            if not len(rows):
                continue
            uv = np.stack([cols, rows], 1)
            origins, directions = rays_from_pixels(
                torch.from_numpy(uv.astype(np.float64)),
                torch.from_numpy(np.asarray(cam.get('label_K', cam['K']),
                                            np.float64)),
                torch.from_numpy(np.asarray(cam['cam2ego'], np.float64)))
            parts.append(cls(origins.numpy(), directions.numpy(),
                             semantic[rows, cols], instance[rows, cols],
                             np.full(len(rows), k), uv,
                             np.zeros(len(rows), np.int64)))
        tokens = [sample['token']]
        if not parts:
            return cls.empty(tokens)
        out = cls.concatenate(parts)
        out.tokens = tokens
        return out

    @classmethod
    def from_frames(cls, samples: Sequence[dict]) -> 'LabelledRays':
        """The labelled rays of several frames of one scene, moved into the
        ego frame of the first (through the poses).

        Args:
            samples (Sequence[dict]): frames (sample contract, 2D labels
                loaded); ``samples[0]`` is the reference frame.

        Returns:
            LabelledRays: ``frames`` index ``samples``.
        """
        if not samples:
            raise ValueError('from_frames needs at least one frame')
        world2ref = np.linalg.inv(np.asarray(samples[0]['ego2global'],
                                             np.float64))
        parts = []
        for index, sample in enumerate(samples):
            rays = cls.from_sample(sample)
            if index:
                rays = rays.transformed(
                    world2ref @ np.asarray(sample['ego2global'], np.float64))
            rays.frames[:] = index
            parts.append(rays)
        out = cls.concatenate(parts)
        out.tokens = [s['token'] for s in samples]
        return out

    @classmethod
    def concatenate(cls, parts: Sequence['LabelledRays']) -> 'LabelledRays':
        """The rays of several containers one after the other (``tokens``
        and ``frames`` are taken as they are)."""
        if not parts:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f.name) for p in parts])
                     for f in fields(cls) if f.name != 'tokens'),
                   tokens=list(parts[0].tokens))

    def transformed(self, transform: np.ndarray) -> 'LabelledRays':
        """The same rays in another frame.

        Args:
            transform (ndarray): (4, 4) from the rays' frame to the new one.
        """
        rotation, shift = transform[:3, :3], transform[:3, 3]
        return LabelledRays(self.origins @ rotation.T + shift,
                            self.directions @ rotation.T, self.classes,
                            self.instances, self.cameras, self.pixels,
                            self.frames, list(self.tokens))

    def select(self, index) -> 'LabelledRays':
        """The rays picked by an index array, slice or boolean mask."""
        return LabelledRays(*(getattr(self, f.name)[index]
                              for f in fields(self) if f.name != 'tokens'),
                            tokens=list(self.tokens))
