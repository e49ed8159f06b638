"""Deformable attention on one feature map, in pure PyTorch (the sampling
of Deformable DETR through ``grid_sample``, no compiled ops)."""
from typing import Optional

import torch
import torch.nn.functional as F
from torch import nn

__all__ = ['deformable_sample', 'DeformableAttention']


def deformable_sample(value: torch.Tensor, locations: torch.Tensor,
                      weights: torch.Tensor) -> torch.Tensor:
    """Attention-weighted bilinear samples of a multi-head feature map.

    Args:
        value (Tensor): (B, M, D, H, W) values of M heads, D channels each.
        locations (Tensor): (B, Q, M, K, 2) sampling locations, (x, y)
            normalized to [0, 1] over the map's width and height (outside:
            zero padding).
        weights (Tensor): (B, Q, M, K) attention weights.

    Returns:
        Tensor: (B, Q, M * D) the weighted sums.
    """
    batch, heads, dims, height, width = value.shape
    _, queries, _, points, _ = locations.shape
    grid = (2 * locations - 1).permute(0, 2, 1, 3, 4).reshape(
        batch * heads, queries, points, 2)
    sampled = F.grid_sample(
        value.reshape(batch * heads, dims, height, width), grid,
        mode='bilinear', padding_mode='zeros', align_corners=False)
    # (B M, D, Q, K) x (B M, 1, Q, K) -> (B, M, D, Q)
    weights = weights.permute(0, 2, 1, 3).reshape(batch * heads, 1, queries,
                                                  points)
    out = (sampled * weights).sum(-1).view(batch, heads * dims, queries)
    return out.transpose(1, 2)


class DeformableAttention(nn.Module):
    """Each query attends to K learned offsets around its reference point
    in each of M heads (one level).

    Args:
        embed_dims (int): channels C of queries and values.
        num_heads (int): heads M.
        num_points (int): sampling points K per head.
        dropout (float): dropout on the output.
    """

    def __init__(self, embed_dims: int = 256, num_heads: int = 8,
                 num_points: int = 4, dropout: float = 0.1):
        super().__init__()
        if embed_dims % num_heads:
            raise ValueError(f'embed_dims {embed_dims} is not divisible by '
                             f'num_heads {num_heads}')
        self.num_heads, self.num_points = num_heads, num_points
        self.offsets = nn.Linear(embed_dims, num_heads * num_points * 2)
        self.weights = nn.Linear(embed_dims, num_heads * num_points)
        self.value_proj = nn.Linear(embed_dims, embed_dims)
        self.output_proj = nn.Linear(embed_dims, embed_dims)
        self.dropout = nn.Dropout(dropout)
        self._init_offsets()

    def _init_offsets(self):
        """Offsets start on rings of growing radius, one direction per
        head (Deformable DETR's initialization)."""
        nn.init.zeros_(self.offsets.weight)
        angles = torch.arange(self.num_heads) * (2 * torch.pi /
                                                 self.num_heads)
        directions = torch.stack([angles.cos(), angles.sin()], -1)
        directions = directions / directions.abs().max(-1, keepdim=True)[0]
        radii = torch.arange(1, self.num_points + 1, dtype=torch.float32)
        bias = directions[:, None] * radii[None, :, None]
        with torch.no_grad():
            self.offsets.bias.copy_(bias.flatten())
        nn.init.zeros_(self.weights.weight)
        nn.init.zeros_(self.weights.bias)
        nn.init.xavier_uniform_(self.value_proj.weight)
        nn.init.zeros_(self.value_proj.bias)
        nn.init.xavier_uniform_(self.output_proj.weight)
        nn.init.zeros_(self.output_proj.bias)

    def forward(self, query: torch.Tensor, reference: torch.Tensor,
                value: torch.Tensor,
                query_pos: Optional[torch.Tensor] = None) -> torch.Tensor:
        """Args:
            query (Tensor): (B, Q, C) queries.
            reference (Tensor): (B, Q, 2) reference points, (x, y)
                normalized to [0, 1] over the value map.
            value (Tensor): (B, C, H, W) the feature map.
            query_pos (Tensor, optional): (B, Q, C) added to the query for
                the offsets and weights.

        Returns:
            Tensor: (B, Q, C) the attended features (projected, dropout
            applied; no residual).
        """
        batch, queries, channels = query.shape
        height, width = value.shape[-2:]
        q = query if query_pos is None else query + query_pos
        offsets = self.offsets(q).view(batch, queries, self.num_heads,
                                       self.num_points, 2)
        weights = self.weights(q).view(batch, queries, self.num_heads,
                                       self.num_points).softmax(-1)
        scale = value.new_tensor([width, height])
        locations = reference[:, :, None, None] + offsets / scale
        value = self.value_proj(value.flatten(2).transpose(1, 2))
        value = value.transpose(1, 2).reshape(
            batch, self.num_heads, channels // self.num_heads, height, width)
        out = deformable_sample(value, locations, weights)
        return self.dropout(self.output_proj(out))
