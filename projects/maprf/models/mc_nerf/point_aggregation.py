"""Aggregating neural points at samples (paper, Eq. 4-5): F3 on every
(sample, neighbour) pair, inverse-squared-distance weights; and each
sample's distance to the neural polylines (the density prior)."""
import torch

from .map_field import MapField
from .neural_points import NeuralPoints
from .ray_sampler import RaySamples

__all__ = ['aggregate_neighbours', 'idw_weights', 'polyline_square_distances']


def idw_weights(square_distances: torch.Tensor, segments: torch.Tensor,
                num_segments: int, eps: float = 1e-6) -> torch.Tensor:
    """Inverse-distance weights ``w_i = 1 / |x - p_i|^2``, normalised over
    each sample's neighbours.

    Args:
        square_distances (Tensor): (K,) squared distances of the pairs,
            m^2.
        segments (Tensor): (K,) int64 the sample of each pair.
        num_segments (int): S, samples.
        eps (float): distance floor, m^2 (a sample on a point).

    Returns:
        Tensor: (K,) weights summing to 1 over each sample's pairs.
    """
    weights = 1.0 / square_distances.clamp_min(eps)
    total = weights.new_zeros(num_segments).index_add_(0, segments, weights)
    return weights / total[segments]


def aggregate_neighbours(field: MapField, samples: RaySamples,
                         points: NeuralPoints) -> torch.Tensor:
    """The aggregated feature of every sample (Eq. 5).

    Args:
        field (MapField): the MC-NeRF's field (F3).
        samples (RaySamples): samples and their neighbours.
        points (NeuralPoints): the batch's neural points (positions
            differentiable: gradients reach F1 through the offsets and the
            weights).

    Returns:
        Tensor: (S, feature_dims) the weighted mean of f_{i,x} over each
        sample's neighbours.
    """
    sample, slot = (samples.neighbours >= 0).nonzero(as_tuple=True)
    point = samples.neighbours[sample, slot]
    offsets = samples.positions[sample] - points.positions[point]
    weights = idw_weights((offsets * offsets).sum(-1), sample, len(samples))
    pair_features = field.point_sample_features(
        field.point_part(points.features)[point], offsets)
    out = pair_features.new_zeros(len(samples), pair_features.shape[1])
    return out.index_add_(0, sample, weights[:, None] * pair_features)


def polyline_square_distances(samples: RaySamples,
                              points: NeuralPoints) -> torch.Tensor:
    """The squared distance of every sample to the nearest neural polyline
    segment that touches one of its neighbours.

    An element's neural points, in order, are the vertices of a polyline:
    a neighbour p_i spans the segments (p_{i-1}, p_i) and (p_i, p_{i+1})
    of its own element; a sample's distance is the smallest over the
    segments of its neighbours (to the point itself where it has no
    segment). Differentiable in the positions (gradients reach F1).

    Args:
        samples (RaySamples): samples and their neighbours.
        points (NeuralPoints): the batch's neural points.

    Returns:
        Tensor: (S,) squared distances, m^2.
    """
    neighbours = samples.neighbours
    if not neighbours.numel():
        return samples.positions.new_zeros(len(samples))
    valid = neighbours >= 0
    count = len(points)
    here = neighbours.clamp_min(0)
    x = samples.positions[:, None]
    best = torch.full(neighbours.shape, float('inf'),
                      dtype=samples.positions.dtype,
                      device=samples.positions.device)
    for step in (-1, 1):
        other = (here + step).clamp(0, max(count - 1, 0))
        same = (valid & (other != here) &
                (points.elements[other] == points.elements[here]) &
                (points.frames[other] == points.frames[here]))
        a = points.positions[here]
        u = torch.where(same[..., None], points.positions[other] - a,
                        torch.zeros_like(a))
        t = (((x - a) * u).sum(-1) /
             (u * u).sum(-1).clamp_min(1e-9)).clamp(0, 1)
        gap = x - a - t[..., None] * u
        square = (gap * gap).sum(-1)
        best = torch.minimum(best, torch.where(
            valid, square, torch.full_like(square, float('inf'))))
    return best.min(1).values
