"""The road surface of the synthetic world: the terrain plus each road's
cross profile, a crown (the centre line higher than the edges) and a cross
slope, so that the two edges of a road sit at different heights and the
ego's lane is tilted otherwise than the road as a whole (as on real roads,
where a ground model taken from the drive's poses misses the far edge).

A profile keeps its edge heights for a shoulder beyond the edges (the
sidewalk, curbs on top) and fades out away from the road and, for a side
road, near the junction (the main road's crown runs through it), so the
surface stays continuous and smooth where roads meet.
"""
from dataclasses import dataclass, field
from typing import Callable, List

import numpy as np

from ...structures import polyline_coordinates

__all__ = ['RoadProfile', 'RoadSurface']

#: Metres over which a profile fades in or out.
RAMP = 12.0
#: Radius of the rounded top of the crown, metres.
CROWN_ROUNDING = 1.0
#: Metres beyond a road's edges where its edge heights are kept.
SHOULDER = 3.0


def _smoothstep(u):
    """0 below 0, 1 above 1, a C1 cubic in between."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3 - 2 * u)


def _rounded_abs(d):
    """|d| with its kink rounded over :data:`CROWN_ROUNDING` metres."""
    return np.sqrt(d * d + CROWN_ROUNDING**2) - CROWN_ROUNDING


@dataclass
class RoadProfile:
    """The cross profile of one road (or one arm of a side road).

    Height above the terrain at station s and offset d (metres along and to
    the left of the centre line): ``w(s) * (crown * (1 - a(d) / a(h)) for
    |d| < h, else 0) + w(s) * f(|d|) * cross_slope * clip(d, -h, h)``, with
    ``a`` the rounded |d|, ``h`` the half width, ``f`` 1 up to
    :data:`SHOULDER` beyond the edges and 0 a :data:`RAMP` further, ``w``
    rising from 0 at station ``start`` to 1 a :data:`RAMP` further.

    Attributes:
        centreline (ndarray): (V, 2) dense centre line (the crown's top),
            world frame, metres.
        half_width (float): centre line to each edge, metres.
        crown (float): height of the centre line above the edges, metres.
        cross_slope (float): rise per metre to the left of the centre
            line's direction (0.02: 2 %).
        start (float): station (metres from the first vertex) where the
            profile starts to fade in; -inf: full everywhere.
    """

    centreline: np.ndarray
    half_width: float
    crown: float = 0.0
    cross_slope: float = 0.0
    start: float = -np.inf

    def __call__(self, x, y):
        """Heights above the terrain at x, y (arrays of one shape, world
        frame, metres)."""
        x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
        station, offset = polyline_coordinates(
            np.stack([x.ravel(), y.ravel()], 1), self.centreline)
        h = self.half_width
        crown = np.where(
            np.abs(offset) < h,
            self.crown * (1 - _rounded_abs(offset) / _rounded_abs(h)), 0.0)
        fade = 1 - _smoothstep((np.abs(offset) - h - SHOULDER) / RAMP)
        tilt = self.cross_slope * np.clip(offset, -h, h) * fade
        weight = _smoothstep((station - self.start) / RAMP)
        return (weight * (crown + tilt)).reshape(x.shape)


@dataclass
class RoadSurface:
    """z(x, y) of the road surface: the terrain plus the roads' profiles.

    Attributes:
        terrain (callable): the terrain's z(x, y) (numpy arrays, world
            frame, metres), e.g. a :class:`.Terrain`.
        profiles (list[RoadProfile]): the roads' cross profiles.
    """

    terrain: Callable
    profiles: List[RoadProfile] = field(default_factory=list)

    def __call__(self, x, y):
        """Heights at x, y (arrays of one shape, world frame, metres)."""
        z = self.terrain(x, y)
        for profile in self.profiles:
            z = z + profile(x, y)
        return z
