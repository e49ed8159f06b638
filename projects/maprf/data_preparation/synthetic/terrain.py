"""Terrain height functions of the synthetic world: grades, crests, sags
and cross-slopes, smooth enough to drive on (slopes up to 9 %)."""
from dataclasses import dataclass

import numpy as np

__all__ = ['Terrain', 'random_terrain']

TERRAINS = ('hilly', 'flat', 'mixed')
#: Steepest slope of a hilly terrain within 90 m of the origin.
MAX_SLOPE = 0.09


@dataclass
class Terrain:
    """z(x, y) = grade . (x, y) + sum_k A_k exp(-|p - c_k|^2 / (2 s_k^2)).

    Attributes:
        grade (ndarray): (2,) dz/dx, dz/dy of the planar part.
        bumps (ndarray): (K, 4) centre x, y, amplitude A (m, negative for
            sags), width s (m).
        kind (str): 'hilly' or 'flat'.
    """

    grade: np.ndarray
    bumps: np.ndarray
    kind: str

    def __call__(self, x, y):
        """Heights at x, y (arrays of one shape, world frame, metres)."""
        x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
        z = self.grade[0] * x + self.grade[1] * y
        for cx, cy, amplitude, width in self.bumps:
            z = z + amplitude * np.exp(-((x - cx)**2 + (y - cy)**2) /
                                       (2 * width * width))
        return z


def random_terrain(rng: np.random.Generator, kind: str) -> Terrain:
    """A random terrain around the origin.

    'hilly': a grade of up to 3 % in a random direction (so both along and
    across the road) and 3 to 5 crests or sags of 1.5 to 3.5 m over widths
    of 9 to 14 times their amplitude (curvatures of about 0.003 to 0.008
    per metre): the road departs from the local tangent plane by up to 1 to
    2 m within 30 m; where hills overlap they are scaled down so that no
    slope within 90 m of the origin exceeds 9 %. 'flat': z = 0.
    'mixed': hilly or flat, even odds.

    Args:
        rng (Generator): the scene's random generator.
        kind (str): 'hilly', 'flat' or 'mixed'.

    Returns:
        Terrain
    """
    if kind not in TERRAINS:
        raise ValueError(f'terrain must be one of {TERRAINS}, got {kind!r}')
    if kind == 'mixed':
        kind = 'hilly' if rng.random() < 0.5 else 'flat'
    if kind == 'flat':
        return Terrain(np.zeros(2), np.zeros((0, 4)), 'flat')
    angle = rng.uniform(0, 2 * np.pi)
    grade = rng.uniform(0, 0.03) * np.array([np.cos(angle), np.sin(angle)])
    num = int(rng.integers(3, 6))
    amplitude = rng.uniform(1.5, 3.5, num) * rng.choice([-1, 1], num)
    width = np.abs(amplitude) * rng.uniform(9, 14, num)
    centre = rng.uniform(-60, 60, size=(num, 2))
    terrain = Terrain(grade, np.column_stack([centre, amplitude, width]),
                      'hilly')
    x, y = np.meshgrid(np.linspace(-90, 90, 91), np.linspace(-90, 90, 91))
    gy, gx = np.gradient(terrain(x, y), 2.0)
    steepest = np.hypot(gx, gy).max()
    if steepest > MAX_SLOPE:  # overlapping hills add up: scale them down
        terrain.grade *= MAX_SLOPE / steepest
        terrain.bumps[:, 2] *= MAX_SLOPE / steepest
    return terrain
