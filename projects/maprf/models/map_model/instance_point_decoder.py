"""InstancePointDecoder: MapQR's decoder of instance queries with
iterative refinement of their points."""
from typing import List, Optional, Sequence, Tuple

import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS
from .feed_forward import FeedForward
from .instance_point_attention import InstancePointAttention

__all__ = ['InstancePointDecoder', 'inverse_sigmoid']


def inverse_sigmoid(x: torch.Tensor, eps: float = 1e-5) -> torch.Tensor:
    """The logit of x, clamped to [eps, 1 - eps] first."""
    x = x.clamp(eps, 1 - eps)
    return torch.log(x / (1 - x))


class _DecoderLayer(nn.Module):
    """Self-attention among instances, instance-point attention, FFN;
    each with a residual and a post-norm."""

    def __init__(self, embed_dims, num_heads, num_points, num_samples,
                 ffn_dims, dropout):
        super().__init__()
        self.self_attn = nn.MultiheadAttention(embed_dims, num_heads,
                                               dropout, batch_first=True)
        self.cross_attn = InstancePointAttention(
            embed_dims, num_points, num_heads, num_samples, dropout)
        self.ffn = FeedForward(embed_dims, ffn_dims, dropout)
        self.dropout = nn.Dropout(dropout)
        self.norms = nn.ModuleList(nn.LayerNorm(embed_dims)
                                   for _ in range(3))

    def forward(self, query, pos, reference, bev):
        q = query + pos
        query = self.norms[0](query + self.dropout(
            self.self_attn(q, q, query, need_weights=False)[0]))
        query = self.norms[1](query + self.cross_attn(
            query + pos, reference, bev))
        return self.norms[2](query + self.ffn(query))


@MODELS.register_module()
class InstancePointDecoder(BaseModule):
    """Decoder layers; after each, that layer's regression branch refines
    the reference points: ``ref = sigmoid(reg(q) + logit(ref))``, detached
    before the next layer.

    Args:
        embed_dims (int): channels C.
        num_layers (int): decoder layers L.
        num_heads (int): attention heads.
        num_points (int): points P per instance.
        num_samples (int): BEV sampling points per head.
        ffn_dims (int): hidden channels of the FFN.
        dropout (float): dropout.
    """

    def __init__(self,
                 embed_dims: int = 256,
                 num_layers: int = 6,
                 num_heads: int = 8,
                 num_points: int = 20,
                 num_samples: int = 4,
                 ffn_dims: int = 512,
                 dropout: float = 0.1,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        self.num_layers = num_layers
        self.layers = nn.ModuleList(
            _DecoderLayer(embed_dims, num_heads, num_points, num_samples,
                          ffn_dims, dropout) for _ in range(num_layers))

    def forward(self, query: torch.Tensor, pos: torch.Tensor,
                reference: torch.Tensor, bev: torch.Tensor,
                reg_branches: Sequence[nn.Module]
                ) -> Tuple[List[torch.Tensor], List[torch.Tensor]]:
        """Args:
            query (Tensor): (B, Q, C) instance content queries.
            pos (Tensor): (B, Q, C) their positional queries.
            reference (Tensor): (B, Q, P, D) initial points normalized to
                [0, 1] over the perception range.
            bev (Tensor): (B, C, H, W) BEV features.
            reg_branches (Sequence[Module]): L modules, (B, Q, C) ->
                (B, Q, P * D) point updates in logit space.

        Returns:
            tuple: the queries after each layer, L x (B, Q, C), and the
            refined points of each layer, L x (B, Q, P, D) normalized
            (attached to the graph).
        """
        states, points = [], []
        for layer, reg in zip(self.layers, reg_branches):
            query = layer(query, pos, reference, bev)
            refined = (reg(query).view(reference.shape) +
                       inverse_sigmoid(reference)).sigmoid()
            states.append(query)
            points.append(refined)
            reference = refined.detach()
        return states, points
