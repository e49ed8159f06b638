"""InstancePointAttention: MapQR's scatter-and-gather attention of
instance queries to the BEV."""
import torch
from torch import nn

from .deformable_attention import DeformableAttention
from .positional_encoding import sine_embedding

__all__ = ['InstancePointAttention']


class InstancePointAttention(nn.Module):
    """Scatter each instance query to its P points, let each point query
    attend to the BEV around its reference point, gather the P results
    back into the instance query.

    Scatter: ``point query = instance query + Linear(sine(ref_xy))`` (x, y
    only, also in 3D). Gather: the P features concatenated, through an
    MLP (P C -> P C / 2 -> C -> C).

    Args:
        embed_dims (int): channels C.
        num_points (int): points P per instance.
        num_heads (int): heads of the BEV deformable attention.
        num_samples (int): sampling points per head.
        dropout (float): dropout.
    """

    def __init__(self, embed_dims: int = 256, num_points: int = 20,
                 num_heads: int = 8, num_samples: int = 4,
                 dropout: float = 0.1):
        super().__init__()
        self.num_points = num_points
        self.point_pos = nn.Linear(embed_dims, embed_dims)
        self.attention = DeformableAttention(embed_dims, num_heads,
                                             num_samples, dropout)
        wide = num_points * embed_dims
        self.gather = nn.Sequential(
            nn.Linear(wide, wide // 2), nn.ReLU(inplace=True),
            nn.Linear(wide // 2, embed_dims), nn.ReLU(inplace=True),
            nn.Linear(embed_dims, embed_dims))
        self.dropout = nn.Dropout(dropout)

    def forward(self, query: torch.Tensor, reference: torch.Tensor,
                bev: torch.Tensor) -> torch.Tensor:
        """Args:
            query (Tensor): (B, Q, C) instance queries (with position).
            reference (Tensor): (B, Q, P, D) reference points normalized to
                [0, 1] over the perception range (x, y used).
            bev (Tensor): (B, C, H, W) BEV features.

        Returns:
            Tensor: (B, Q, C) gathered features (no residual).
        """
        batch, queries, channels = query.shape
        xy = reference[..., :2]
        points = query[:, :, None] + self.point_pos(
            sine_embedding(xy, channels // 2))
        out = self.attention(points.flatten(1, 2), xy.flatten(1, 2), bev)
        out = out.view(batch, queries, self.num_points * channels)
        return self.dropout(self.gather(out))
