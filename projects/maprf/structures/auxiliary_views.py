"""AuxiliaryViews: a frame's auxiliary frames as a matcher sees them, the
labelled rays of each in its own ego frame and the pose that carries the
frame's ego coordinates into it."""
from dataclasses import dataclass, field
from typing import List, Sequence

import numpy as np

from .labelled_rays import LabelledRays

__all__ = ['AuxiliaryViews']


@dataclass
class AuxiliaryViews:
    """The A auxiliary frames of one reference frame.

    Attributes:
        rays (list[LabelledRays]): A items, view a's labelled rays in view
            a's own ego frame (its ``frames`` all 0, its ``tokens`` its
            own token); instance ids are scene-wide, as the reference
            frame's.
        ref2view (ndarray): (A, 4, 4) float64, the reference frame's ego
            frame to view a's ego frame (metres).
        tokens (list[str]): the A views' tokens.
    """

    rays: List[LabelledRays]
    ref2view: np.ndarray
    tokens: List[str] = field(default_factory=list)

    def __post_init__(self):
        self.rays = list(self.rays)
        self.ref2view = np.asarray(self.ref2view,
                                   np.float64).reshape(-1, 4, 4)
        self.tokens = list(self.tokens)
        if not len(self.rays) == len(self.ref2view) == len(self.tokens):
            raise ValueError(
                f'AuxiliaryViews: {len(self.rays)} ray sets, '
                f'{len(self.ref2view)} poses and {len(self.tokens)} tokens')

    def __len__(self) -> int:
        return len(self.rays)

    @classmethod
    def empty(cls) -> 'AuxiliaryViews':
        """No auxiliary view."""
        return cls([], np.zeros((0, 4, 4)), [])

    @classmethod
    def from_samples(cls, reference: dict,
                     samples: Sequence[dict]) -> 'AuxiliaryViews':
        """The views of a frame's auxiliary frames.

        Args:
            reference (dict): the frame (sample contract: ``ego2global``,
                (4, 4) ego to world, metres).
            samples (Sequence[dict]): its auxiliary frames (sample
                contract, 2D labels loaded), same scene.

        Returns:
            AuxiliaryViews: one view per sample, in order.
        """
        ref2world = np.asarray(reference['ego2global'], np.float64)
        return cls([LabelledRays.from_sample(s) for s in samples],
                   [np.linalg.inv(np.asarray(s['ego2global'], np.float64))
                    @ ref2world for s in samples],
                   [s['token'] for s in samples])

    def points_in(self, view: int, points: np.ndarray) -> np.ndarray:
        """Points of the reference ego frame in view ``view``'s ego frame.

        Args:
            view (int): the view's index, 0 to A - 1.
            points (ndarray): (..., 3) reference ego frame, metres.

        Returns:
            ndarray: (..., 3) float64, the view's ego frame, metres.
        """
        transform = self.ref2view[view]
        return (np.asarray(points, np.float64) @ transform[:3, :3].T
                + transform[:3, 3])
