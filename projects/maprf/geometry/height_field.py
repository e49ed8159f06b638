"""Raster height fields z = h(x, y) and ray intersection with them."""
from typing import Union

import torch
import torch.nn.functional as F

__all__ = ['HeightField', 'intersect_rays_height_field']

#: Slack of the extent test, in normalised grid units (1 = half the
#: raster): absorbs rounding for points on the edge.
_EDGE_SLACK = 1e-6

#: |d| at or below which a ray counts as parallel to a bounding slab.
_PARALLEL = 1e-12

#: Margin (metres) added to the height range a ray is marched through, so
#: that the surface is strictly below a ray entering that range from above.
_Z_MARGIN = 0.01

#: March steps evaluated per ray and iteration; rays that found their
#: bracket or left the raster drop out between iterations.
_BLOCK = 12


class HeightField:
    """A raster height map z = h(x, y), bilinear between cell centres.

    ``heights[i, j]`` is the height at the cell centre x = origin[0] +
    j * resolution, y = origin[1] + i * resolution (rows along y, columns
    along x). The surface is defined on the extent from the first to the
    last cell centre, x in [origin[0], origin[0] + (W - 1) * resolution]
    and likewise y.

    Args:
        heights (Tensor): (H, W) finite heights, metres, H, W >= 2, in the
            field's frame (usually the world frame); float32 or float64.
        origin (Tensor): (2,) x, y of the centre of cell [0, 0], metres,
            same frame (kept in float64).
        resolution (float): cell size, metres per cell.

    Attributes:
        heights (Tensor): (H, W) the heights as given.
        origin (Tensor): (2,) float64, the first cell centre, metres.
        upper (Tensor): (2,) float64, the last cell centre, metres.
        resolution (float): metres per cell.
        min_height (float): the lowest height, metres.
        max_height (float): the highest height, metres.
    """

    def __init__(self, heights: torch.Tensor, origin: torch.Tensor,
                 resolution: float):
        if heights.ndim != 2 or min(heights.shape) < 2:
            raise ValueError('heights must have shape (H, W) with H, W >= '
                             f'2, got {tuple(heights.shape)}')
        if not bool(torch.isfinite(heights).all()):
            raise ValueError('heights must be finite')
        if not resolution > 0:
            raise ValueError(f'resolution must be > 0, got {resolution}')
        self.heights = heights
        self.resolution = float(resolution)
        self.origin = torch.as_tensor(
            origin, dtype=torch.float64, device=heights.device).reshape(2)
        size = heights.new_tensor(heights.shape[::-1], dtype=torch.float64)
        self.upper = self.origin + (size - 1) * self.resolution
        self._scale = 2 / (self.upper - self.origin)
        self.min_height = float(heights.min())
        self.max_height = float(heights.max())

    def _grid(self, xy):
        """(..., 2) points -> grid_sample coordinates (..., 2), -1 and 1 at
        the first and last cell centres."""
        lower, scale = self.origin.to(xy.dtype), self._scale.to(xy.dtype)
        return (xy - lower) * scale - 1

    def _lookup(self, grid):
        """Bilinear heights (...) at grid coordinates (..., 2), clamped to
        the border, in the promoted dtype of grid and heights."""
        flat = grid.reshape(1, 1, -1, 2).to(self.heights.dtype)
        z = F.grid_sample(
            self.heights[None, None],
            flat,
            mode='bilinear',
            padding_mode='border',
            align_corners=True)
        dtype = torch.promote_types(grid.dtype, self.heights.dtype)
        return z.reshape(grid.shape[:-1]).to(dtype)

    def sample_layers(self, layers: torch.Tensor,
                      xy: torch.Tensor) -> torch.Tensor:
        """Bilinear values of other rasters on this field's grid (colours,
        normals, ...), clamped to the border.

        Args:
            layers (Tensor): (C, H, W) rasters with the heights' shape.
            xy (Tensor): (N, 2) points x, y in the field's frame, metres.

        Returns:
            Tensor: (N, C) values, dtype of ``layers``.
        """
        grid = self._grid(xy.to(layers.dtype)).to(layers.dtype)
        out = F.grid_sample(layers[None], grid.reshape(1, 1, -1, 2),
                            mode='bilinear', padding_mode='border',
                            align_corners=True)
        return out[0, :, 0].T

    @staticmethod
    def _inside(grid):
        """(..., 2) grid coordinates -> (...) bool, within the extent."""
        return (grid.abs() <= 1 + _EDGE_SLACK).all(-1)

    def contains(self, xy: torch.Tensor) -> torch.Tensor:
        """Whether points lie within the raster extent.

        Args:
            xy (Tensor): (..., 2) points x, y in the field's frame, metres.

        Returns:
            Tensor: (...) bool, True between the first and last cell centres
            in both x and y (NaN points are outside).
        """
        return self._inside(self._grid(xy))

    def sample(self, xy: torch.Tensor) -> torch.Tensor:
        """Heights at points, bilinear between cell centres.

        Args:
            xy (Tensor): (..., 2) points x, y in the field's frame, metres.

        Returns:
            Tensor: (...) heights, metres, NaN outside the extent; dtype the
            promotion of those of ``xy`` and the heights.
        """
        grid = self._grid(xy)
        z = self._lookup(grid)
        return torch.where(self._inside(grid), z, z.new_tensor(float('nan')))

    def normals(self, xy: torch.Tensor) -> torch.Tensor:
        """Unit normals of the bilinear surface, pointing up.

        The gradient is taken by central differences of :meth:`sample` at
        +-resolution / 2, one-sided where that leaves the extent.

        Args:
            xy (Tensor): (..., 2) points x, y in the field's frame, metres.

        Returns:
            Tensor: (..., 3) unit normals (z component > 0) in the field's
            frame, NaN outside the extent.
        """
        half = self.resolution / 2
        offsets = xy.new_tensor([[half, 0], [-half, 0], [0, half],
                                 [0, -half]]).reshape((4, ) + (1, ) *
                                                      (xy.ndim - 1) + (2, ))
        probes = torch.minimum(
            torch.maximum(xy + offsets, self.origin.to(xy.dtype)),
            self.upper.to(xy.dtype))
        z = self._lookup(self._grid(probes))
        slope_x = (z[0] - z[1]) / (probes[0, ..., 0] - probes[1, ..., 0])
        slope_y = (z[2] - z[3]) / (probes[2, ..., 1] - probes[3, ..., 1])
        normal = torch.stack([-slope_x, -slope_y, torch.ones_like(slope_x)],
                             -1)
        normal = normal / torch.linalg.vector_norm(normal, dim=-1,
                                                   keepdim=True)
        return torch.where(
            self.contains(xy)[..., None], normal,
            normal.new_tensor(float('nan')))


def _slab(origins, directions, lower, upper):
    """Parameter interval (t_enter, t_exit), each (N,), in which rays lie
    within the axis-aligned box [lower, upper] ((D,) each, D coordinates of
    origins and directions (N, D)); t_enter > t_exit where they miss it."""
    parallel = directions.abs() <= _PARALLEL
    safe = torch.where(parallel, torch.ones_like(directions), directions)
    t_a, t_b = (lower - origins) / safe, (upper - origins) / safe
    inf = torch.full_like(t_a, float('inf'))
    inside = (origins >= lower) & (origins <= upper)
    t_enter = torch.where(parallel, torch.where(inside, -inf, inf),
                          torch.minimum(t_a, t_b)).amax(-1)
    t_exit = torch.where(parallel, torch.where(inside, inf, -inf),
                         torch.maximum(t_a, t_b)).amin(-1)
    return t_enter, t_exit


def _ray_grid(field, origins, directions):
    """Rays (N, 3) packed for marching: (N, 6), the origin and direction
    x, y in grid units (``field._grid``), then origin z and direction z."""
    return torch.cat([
        field._grid(origins[:, :2]),
        directions[:, :2] * field._scale.to(directions.dtype),
        origins[:, 2:], directions[:, 2:]
    ], 1)


def _gap(field, rays, t):
    """f = ray z - surface height at distances t (M, S) along packed rays
    (M, >= 6) (see ``_ray_grid``): (M, S), positive above the surface;
    heights clamped at the border."""
    grid = t.new_empty(t.shape + (2, ))
    torch.addcmul(rays[:, 0:1], t, rays[:, 2:3], out=grid[..., 0])
    torch.addcmul(rays[:, 1:2], t, rays[:, 3:4], out=grid[..., 1])
    z = torch.addcmul(rays[:, 4:5], t, rays[:, 5:6])
    return z - field._lookup(grid).to(z.dtype)


def _march(field, rays, t_start, t_end, steps):
    """Coarse march of packed rays (N, 6) over the distances ``steps``
    (S + 1,), from t_start to t_end (N,) per ray: the bracket (t_a, t_b),
    each (N,), of the first step where f goes from > 0 to <= 0; NaN where
    there is none or f(t_start) <= 0."""
    bracket = rays.new_full((2, len(rays)), float('nan'))
    idx = torch.nonzero(t_start < t_end)[:, 0]
    t_prev = t_start[idx, None]
    idx = idx[_gap(field, rays[idx], t_prev)[:, 0] > 0]
    # Columns: the packed ray (6), t_end, t_prev; f > 0 up to t_prev.
    state = torch.cat([rays[idx], t_end[idx, None], t_start[idx, None]], 1)
    # windows[k] = steps[k:k + _BLOCK], padded with t_max.
    windows = torch.cat([steps, steps[-1:].expand(_BLOCK)]).unfold(
        0, _BLOCK, 1)
    k = torch.searchsorted(steps, t_start[idx], right=True)
    while len(idx):
        t = torch.minimum(windows.index_select(0, k), state[:, 6:7])
        below = _gap(field, state, t) <= 0
        found = below.any(1)
        rows = torch.nonzero(found)[:, 0]
        first = below[rows].to(torch.uint8).argmax(1)
        bracket[:, idx[rows]] = torch.stack([
            torch.where(first == 0, state[rows, 7],
                        t[rows, (first - 1).clamp_min(0)]), t[rows, first]
        ])
        keep = ~found & (t[:, -1] < state[:, 6])
        state[:, 7] = t[:, -1]
        idx, k, state = idx[keep], k[keep] + _BLOCK, state[keep]
    return bracket.unbind(0)


@torch.no_grad()
def intersect_rays_height_field(origins: torch.Tensor,
                                directions: torch.Tensor,
                                field: HeightField,
                                t_max: Union[float, torch.Tensor],
                                num_steps: int = 96,
                                num_refine: int = 12):
    """First intersections of rays with a height field's surface.

    With f(t) = o_z + t d_z - h(o_xy + t d_xy), the hit is the first t in
    (0, t_max] where f changes from > 0 (above the surface) to <= 0. A
    coarse march brackets it, then bisection and a last linear
    interpolation refine it. March samples lie at t_k = t_max (16^(k / S)
    - 1) / 15, k = 0..S (S = ``num_steps``): steps grow geometrically, the
    step at distance t is about (t + t_max / 15) ln(16) / S (defaults with
    t_max = 150 m: 0.29 m at the origin, 1.7 m at 50 m, 4.6 m at 150 m). The
    march covers only the part of each ray over the raster and within the
    raster's height range. A surface feature narrower than the step at its
    distance can be stepped over; a wider one is found first. A ray that
    starts (or enters the raster) at or below the surface has no hit.
    Computed without autograd.

    Args:
        origins (Tensor): (N, 3) ray origins in the field's frame, metres.
        directions (Tensor): (N, 3) unit ray directions, same frame.
        field (HeightField): the surface.
        t_max (float | Tensor): the farthest hit, metres, > 0 (a number
            or a 0-d tensor).
        num_steps (int): coarse march steps S up to ``t_max``.
        num_refine (int): bisection iterations on each bracket (each halves
            it).

    Returns:
        tuple: ``t`` (N,) distance to the hit along the ray, metres, inf
        where there is none within ``t_max`` or the ray leaves the raster
        before hitting; and ``hit`` (N,) bool. Dtype and device of
        ``origins``.
    """
    t_max = float(t_max)
    if not 0 < t_max < float('inf'):
        raise ValueError(f't_max must be finite and > 0, got {t_max}')
    if num_steps < 1 or num_refine < 0:
        raise ValueError('num_steps must be >= 1 and num_refine >= 0, got '
                         f'{num_steps} and {num_refine}')
    dtype, device = origins.dtype, origins.device
    lower = torch.cat([
        field.origin.to(dtype),
        origins.new_tensor([field.min_height - _Z_MARGIN])
    ])
    upper = torch.cat([
        field.upper.to(dtype),
        origins.new_tensor([field.max_height + _Z_MARGIN])
    ])
    t_enter, t_exit = _slab(origins, directions, lower, upper)
    k = torch.arange(num_steps + 1, dtype=torch.float64, device=device)
    steps = (t_max * (16.0**(k / num_steps) - 1) / 15).to(dtype)
    steps[-1] = t_max
    rays = _ray_grid(field, origins, directions)
    t_a, t_b = _march(field, rays, t_enter.clamp_min(0),
                      t_exit.clamp_max(t_max), steps)
    hit = ~torch.isnan(t_a)
    idx = torch.nonzero(hit)[:, 0]
    rays, t_a, width = rays[idx], t_a[idx], t_b[idx] - t_a[idx]
    # Bisection: f(t_a) > 0 >= f(t_a + width * 2^-i) throughout.
    for i in range(1, num_refine + 1):
        t_mid = torch.add(t_a, width, alpha=0.5**i)
        above = _gap(field, rays, t_mid[:, None])[:, 0] > 0
        t_a = torch.where(above, t_mid, t_a)
    ends = torch.stack([t_a, torch.add(t_a, width, alpha=0.5**num_refine)],
                       1)
    f_a, f_b = _gap(field, rays, ends).unbind(1)
    fraction = torch.where(f_a > f_b, f_a / (f_a - f_b),
                           torch.full_like(f_a, 0.5)).clamp(0, 1)
    t = origins.new_full((len(origins), ), float('inf'))
    t[idx] = torch.addcmul(t_a, fraction, ends[:, 1] - t_a)
    return t, hit
