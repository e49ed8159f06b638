"""Volume rendering of ray samples (paper, Eq. 8-9): weights
``w_j = T_j (1 - exp(-sigma_j delta))`` with the transmittance ``T_j``
accumulated over the ray's earlier samples, and the weighted sums of
per-sample values; plus the samples of largest density and weight (the
pseudo labels' points).

Samples are given ray by ray, nearest first (as the sampler makes them);
the skipped samples between them have zero density, so they change no
transmittance and need no evaluation.
"""
from typing import Tuple

import torch

__all__ = ['render_weights', 'render_values', 'ray_argmax_depth']


def render_weights(density: torch.Tensor, rays: torch.Tensor,
                   num_rays: int, step: float
                   ) -> Tuple[torch.Tensor, torch.Tensor]:
    """Compositing weights of samples and the opacity of their rays.

    Args:
        density (Tensor): (S,) densities, 1/m.
        rays (Tensor): (S,) int64 each sample's ray, ascending.
        num_rays (int): M.
        step (float): the sample spacing delta, metres.

    Returns:
        tuple: ``weights`` (S,) and ``opacity`` (M,) = their sum per ray.
    """
    optical = (density * step).double()
    total = torch.cumsum(optical, 0)
    # the optical depth before each ray's first sample, per ray
    start = torch.zeros(num_rays, dtype=total.dtype, device=total.device)
    start.scatter_reduce_(0, rays, total - optical, 'amin',
                          include_self=False)
    before = (total - optical - start[rays]).clamp_min(0)
    weights = (torch.exp(-before) * -torch.expm1(-optical)).to(
        density.dtype)
    opacity = weights.new_zeros(num_rays).index_add_(0, rays, weights)
    return weights, opacity


def render_values(weights: torch.Tensor, values: torch.Tensor,
                  rays: torch.Tensor, num_rays: int) -> torch.Tensor:
    """``sum_j w_j v_j`` per ray: (S,) weights, (S, D) values, (S,) rays
    -> (M, D)."""
    out = values.new_zeros(num_rays, values.shape[1])
    return out.index_add_(0, rays, weights[:, None] * values)


def ray_argmax_depth(values: torch.Tensor, depths: torch.Tensor,
                     rays: torch.Tensor, num_rays: int
                     ) -> Tuple[torch.Tensor, torch.Tensor]:
    """The largest value per ray and the depth of the (nearest) sample
    that has it.

    Args:
        values (Tensor): (S,) e.g. densities or weights (>= 0).
        depths (Tensor): (S,) sample depths, metres.
        rays (Tensor): (S,) int64 each sample's ray.
        num_rays (int): M.

    Returns:
        tuple: ``maximum`` (M,) and ``depth`` (M,) metres, both 0 for rays
        without samples.
    """
    values, depths = values.detach(), depths.detach()
    maximum = values.new_zeros(num_rays).scatter_reduce_(
        0, rays, values, 'amax', include_self=False)
    at_max = values >= maximum[rays]
    far = torch.full_like(depths, float('inf'))
    depth = torch.full((num_rays, ), float('inf'), dtype=depths.dtype,
                       device=depths.device).scatter_reduce_(
        0, rays, torch.where(at_max, depths, far), 'amin')
    return maximum, torch.where(torch.isfinite(depth), depth,
                                torch.zeros_like(depth))
