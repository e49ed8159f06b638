"""MapField: the MC-NeRF's sub-MLPs F1..F7 (paper, Eq. 3-7), three-layer
ReLU MLPs on 64-d features with a frequency encoding of positions and
offsets."""
from typing import Optional, Tuple

import torch
import torch.nn.functional as F
from torch import nn

from .frequency_encoding import FrequencyEncoding

__all__ = ['mlp', 'MapField']


def mlp(in_dims: int, hidden_dims: int, out_dims: int) -> nn.Sequential:
    """Three fully connected layers with ReLU between them.

    Args:
        in_dims (int): input channels.
        hidden_dims (int): hidden channels.
        out_dims (int): output channels.
    """
    return nn.Sequential(nn.Linear(in_dims, hidden_dims), nn.ReLU(),
                         nn.Linear(hidden_dims, hidden_dims), nn.ReLU(),
                         nn.Linear(hidden_dims, out_dims))


class MapField(nn.Module):
    """F1..F7 of the MC-NeRF.

    - F1: instance feature -> offsets of the element's P points (zero at
      initialisation: neural points start on the prediction), each
      coordinate bounded to ``max_offset`` (``max_offset * tanh(F1 /
      max_offset)``: the points stay near the conditioning map);
    - F2: (instance feature, encoded point) -> point feature f_i;
    - F3: (f_i, encoded offset x - p_i) -> f_{i,x}; its first layer is
      split so the f_i part is computed once per neural point
      (:meth:`point_part`) and gathered per neighbour;
    - F4: (aggregated feature, encoded x) -> f_x;
    - F5, F6, F7: f_x -> density (shifted softplus, 1/m), semantic logits,
      instance embedding.

    Args:
        instance_dims (int): C of the instance features.
        num_points (int): P, points per element.
        feature_dims (int): point and sample features.
        hidden_dims (int): hidden channels of every MLP.
        num_classes (int): semantic logits.
        embed_dims (int): instance embedding channels.
        encoding (dict): :class:`FrequencyEncoding` arguments.
        density_shift (float): density = softplus(F5 - shift), 1/m.
        max_offset (float): the largest offset F1 gives a point along each
            axis, metres.
    """

    def __init__(self,
                 instance_dims: int,
                 num_points: int = 20,
                 feature_dims: int = 64,
                 hidden_dims: int = 64,
                 num_classes: int = 3,
                 embed_dims: int = 8,
                 encoding: dict = None,
                 density_shift: float = 1.0,
                 max_offset: float = 1.0):
        super().__init__()
        if max_offset <= 0:
            raise ValueError(f'max_offset must be > 0, got {max_offset}')
        self.max_offset = max_offset
        self.encode = FrequencyEncoding(**(encoding or {}))
        enc = self.encode.out_dims(3)
        self.num_points = num_points
        self.density_shift = density_shift
        self.f1 = mlp(instance_dims, hidden_dims, num_points * 3)
        nn.init.zeros_(self.f1[-1].weight)
        nn.init.zeros_(self.f1[-1].bias)
        self.f2 = mlp(instance_dims + enc, hidden_dims, feature_dims)
        # F3; its first layer is applied in two parts (see point_part)
        self.f3 = mlp(feature_dims + enc, hidden_dims, feature_dims)
        self.feature_dims = feature_dims
        self.f4 = mlp(feature_dims + enc, hidden_dims, feature_dims)
        self.f5 = mlp(feature_dims, hidden_dims, 1)
        self.f6 = mlp(feature_dims, hidden_dims, num_classes)
        self.f7 = mlp(feature_dims, hidden_dims, embed_dims)

    def neural_points(self, points: torch.Tensor, features: torch.Tensor
                      ) -> Tuple[torch.Tensor, torch.Tensor]:
        """Eq. 3: neural points of N elements.

        Args:
            points (Tensor): (N, P, 3) predicted points q_i, ego frame,
                metres.
            features (Tensor): (N, C) their instance features.

        Returns:
            tuple: positions p_i (N, P, 3), metres, and features f_i
            (N, P, feature_dims).
        """
        offsets = self.max_offset * torch.tanh(
            self.f1(features).view(points.shape) / self.max_offset)
        positions = points + offsets
        expanded = features[:, None].expand(-1, points.shape[1], -1)
        return positions, self.f2(torch.cat(
            [expanded, self.encode(positions)], -1))

    def point_part(self, point_features: torch.Tensor) -> torch.Tensor:
        """(Np, feature_dims) f_i -> (Np, hidden_dims) their share of F3's
        first layer (bias included)."""
        first = self.f3[0]
        return F.linear(point_features, first.weight[:, :self.feature_dims],
                        first.bias)

    def point_sample_features(self, point_part: torch.Tensor,
                              offsets: torch.Tensor) -> torch.Tensor:
        """Eq. 4: f_{i,x} of (neural point, sample) pairs.

        Args:
            point_part (Tensor): (K, hidden_dims) :meth:`point_part` of
                each pair's neural point.
            offsets (Tensor): (K, 3) x - p_i, metres.

        Returns:
            Tensor: (K, feature_dims).
        """
        offset_part = F.linear(self.encode(offsets),
                               self.f3[0].weight[:, self.feature_dims:])
        return self.f3[2:](F.relu(point_part + offset_part))

    def sample_features(self, aggregated: torch.Tensor,
                        positions: torch.Tensor) -> torch.Tensor:
        """Eq. 6: f_x from the aggregated feature (S, feature_dims) and the
        sample positions (S, 3), metres."""
        return self.f4(torch.cat([aggregated, self.encode(positions)], -1))

    def layer_shapes(self, elements: int, points: int, pairs: int,
                     samples: int):
        """The fully connected layers one forward pass evaluates, as
        (rows, in, out) (what its MLP work costs: 2 x rows x in x out
        FLOPs each).

        Args:
            elements (int): N, elements (F1 rows).
            points (int): Np, neural points (F2 and F3's point part).
            pairs (int): (sample, neighbour) pairs (the rest of F3).
            samples (int): S, samples (F4..F7).

        Returns:
            list[tuple]: (rows, in_features, out_features) per layer.
        """
        def linears(module):
            return [m for m in module if isinstance(m, nn.Linear)]

        shapes = [(rows, m.in_features, m.out_features)
                  for rows, module in ((elements, self.f1), (points, self.f2),
                                       (samples, self.f4), (samples, self.f5),
                                       (samples, self.f6), (samples, self.f7))
                  for m in linears(module)]
        first, *rest = linears(self.f3)
        shapes.append((points, self.feature_dims, first.out_features))
        shapes.append((pairs, first.in_features - self.feature_dims,
                       first.out_features))
        shapes += [(pairs, m.in_features, m.out_features) for m in rest]
        return shapes

    def heads(self, sample_features: torch.Tensor,
              density_offset: Optional[torch.Tensor] = None):
        """Eq. 7: density (S,) 1/m, semantic logits (S, classes) and
        instance embeddings (S, embed_dims) of f_x (S, feature_dims);
        ``density_offset`` (S,), if given, is added to F5's output before
        the softplus (the MC-NeRF's density prior)."""
        raw = self.f5(sample_features)[:, 0] - self.density_shift
        if density_offset is not None:
            raw = raw + density_offset
        density = F.softplus(raw)
        return (density, self.f6(sample_features),
                self.f7(sample_features))
