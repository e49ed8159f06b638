"""Ray sampling with empty-space skipping: samples every ``step`` metres
from ``near`` to ``far`` along each ray, of which only those within
``radius`` of a neural point of the ray's frame are kept; each kept sample
comes with its K nearest neural points within that radius.

How: a ray passes within ``radius`` of a point over one interval of its
depth (the chord of the point's ball), so each (ray, point) pair marks the
samples of its chord in a difference array along the ray, and a sample is
kept where any chord covers it; no sample is evaluated far from every
neural point. The points whose balls a ray crosses (at most
``max_candidates``, nearest to the ray first) are its candidates, and a
sample's neighbours are found among its ray's candidates (any point within
``radius`` of a sample is within ``radius`` of its ray). A ray that passes
no neural point has no samples: zero density, nothing rendered (opacity
0, semantics 0). Pure PyTorch, vectorised over rays, points and samples.
"""
import math
from dataclasses import dataclass

import torch

__all__ = ['RaySamples', 'sample_near_points']

#: (ray, point) pairs per chunk of rays.
_CHUNK = 4_000_000


@dataclass
class RaySamples:
    """The kept samples of M rays, ray by ray, nearest first.

    Attributes:
        positions (Tensor): (S, 3) sample positions, metres (the ray's
            frame).
        depths (Tensor): (S,) distances along their rays, metres.
        rays (Tensor): (S,) int64 the ray of each sample, ascending.
        neighbours (Tensor): (S, K) int64 indices of the sample's nearest
            neural points (nearest first), -1 past the last within
            ``radius``; every sample has at least one.
        num_rays (int): M.
    """

    positions: torch.Tensor
    depths: torch.Tensor
    rays: torch.Tensor
    neighbours: torch.Tensor
    num_rays: int

    def __len__(self) -> int:
        return len(self.rays)

    def select(self, keep: torch.Tensor) -> 'RaySamples':
        """The samples a (S,) bool mask keeps (rays and their number
        unchanged)."""
        return RaySamples(self.positions[keep], self.depths[keep],
                          self.rays[keep], self.neighbours[keep],
                          self.num_rays)


def _frame_table(point_frames, num_frames):
    """(B, Np_max) point indices of each frame, -1 padded."""
    counts = torch.bincount(point_frames, minlength=num_frames)
    width = int(counts.max()) if len(point_frames) else 0
    starts = torch.cumsum(counts, 0) - counts
    slot = torch.arange(width, device=point_frames.device)
    index = starts[:, None] + slot[None]
    return torch.where(slot[None] < counts[:, None], index,
                       torch.full_like(index, -1))


def _candidates(origins, directions, ray_frames, positions, table, radius,
                near, far, max_candidates):
    """Per ray the indices (M, C) of the points whose ball it crosses
    within [near, far] (-1 padded, nearest to the ray first), their
    depths along the ray (M, C) and half chords (M, C)."""
    index = table[ray_frames]  # (M, W)
    valid = index >= 0
    rel = positions[index.clamp_min(0)] - origins[:, None]  # (M, W, 3)
    along = (rel * directions[:, None]).sum(-1)
    square = (rel * rel).sum(-1) - along * along
    inside = (valid & (square < radius * radius) & (along > near - radius)
              & (along < far + radius))
    count = min(int(inside.sum(1).max()) if inside.numel() else 0,
                max_candidates)
    key = torch.where(inside, square, torch.full_like(square, float('inf')))
    key, order = key.topk(count, dim=1, largest=False)
    found = torch.isfinite(key)
    chosen = torch.where(found, index.gather(1, order),
                         torch.full_like(order, -1))
    half = torch.sqrt((radius * radius - key).clamp_min(0))
    return chosen, along.gather(1, order), torch.where(found, half,
                                                       torch.zeros_like(half))


def sample_near_points(origins: torch.Tensor, directions: torch.Tensor,
                       ray_frames: torch.Tensor, positions: torch.Tensor,
                       point_frames: torch.Tensor, num_frames: int,
                       near: float = 0.3, far: float = 35.0,
                       step: float = 0.3, radius: float = 2.0,
                       num_neighbours: int = 8,
                       max_candidates: int = 64) -> RaySamples:
    """The samples of rays near neural points of their own frames (see the
    module's description).

    Args:
        origins (Tensor): (M, 3) ray origins, metres (each ray in its
            frame's ego frame).
        directions (Tensor): (M, 3) unit directions.
        ray_frames (Tensor): (M,) int64 the frame of each ray.
        positions (Tensor): (Np, 3) neural point positions (detached here),
            metres.
        point_frames (Tensor): (Np,) int64 their frames, ascending.
        num_frames (int): B, frames in the batch.
        near (float): the first sample's depth, metres.
        far (float): no sample beyond this depth, metres.
        step (float): sample spacing along the ray, metres.
        radius (float): samples and neighbours within this distance of a
            neural point, metres.
        num_neighbours (int): K.
        max_candidates (int): points considered per ray, at most.

    Returns:
        RaySamples
    """
    device = origins.device
    positions = positions.detach()
    steps = math.floor((far - near) / step + 1e-6) + 1
    if not len(origins):
        return RaySamples(origins[:0], origins[:0, 0], ray_frames[:0],
                          ray_frames[:0, None].expand(0, num_neighbours), 0)
    table = _frame_table(point_frames, num_frames)
    per_ray = max(table.shape[1], 1)
    chunk = max(1, _CHUNK // per_ray)
    kept_rays, kept_steps, kept_candidates = [], [], []
    for start in range(0, len(origins), chunk):
        sl = slice(start, start + chunk)
        chosen, along, half = _candidates(origins[sl], directions[sl],
                                          ray_frames[sl], positions, table,
                                          radius, near, far, max_candidates)
        rows = chosen.shape[0]
        ok = chosen >= 0
        first = torch.ceil((along - half - near) / step).clamp(0, steps)
        last = torch.floor((along + half - near) / step).clamp(-1, steps - 1)
        ok &= first <= last
        marks = torch.zeros(rows, steps + 1, device=device)
        marks.scatter_add_(1, first.long().clamp(0, steps), ok.float())
        marks.scatter_add_(1, (last.long() + 1).clamp(0, steps), -ok.float())
        covered = torch.cumsum(marks, 1)[:, :steps] > 0.5
        ray, k = covered.nonzero(as_tuple=True)
        kept_rays.append(ray + start)
        kept_steps.append(k)
        kept_candidates.append((chosen, ray))
    rays = torch.cat(kept_rays)
    depths = near + torch.cat(kept_steps).to(origins.dtype) * step
    samples = origins[rays] + depths[:, None] * directions[rays]
    width = max(c.shape[1] for c, _ in kept_candidates)
    candidates = torch.cat([
        torch.nn.functional.pad(c, (0, width - c.shape[1]), value=-1)[r]
        for c, r in kept_candidates
    ])  # (S, C): the candidates of each sample's ray
    gap = samples[:, None] - positions[candidates.clamp_min(0)]
    square = (gap * gap).sum(-1)
    square = torch.where((candidates >= 0) & (square <= radius * radius),
                         square, torch.full_like(square, float('inf')))
    count = min(num_neighbours, width)
    square, order = square.topk(count, dim=1, largest=False)
    neighbours = torch.where(torch.isfinite(square),
                             candidates.gather(1, order),
                             torch.full_like(order, -1))
    return RaySamples(samples, depths, rays, neighbours, len(origins))
