"""BEVFormerEncoder: learned BEV queries lifted from multi-camera features
(BEVFormer's encoder without history, with MapQR's height-kernel
cross-attention)."""
from typing import Optional, Sequence

import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS
from .deformable_attention import DeformableAttention
from .feed_forward import FeedForward
from .height_kernel_attention import HeightKernelAttention

__all__ = ['BEVFormerEncoder']


class _EncoderLayer(nn.Module):
    """BEV self-attention, height-kernel cross-attention, FFN; each with a
    residual and a post-norm."""

    def __init__(self, embed_dims, num_heads, num_points, heights,
                 kernel_size, num_cams, ffn_dims, dropout, chunk_size):
        super().__init__()
        self.self_attn = DeformableAttention(embed_dims, num_heads,
                                             num_points, dropout)
        self.cross_attn = HeightKernelAttention(
            embed_dims, num_heads, heights, kernel_size, num_cams,
            dropout=dropout, chunk_size=chunk_size)
        self.ffn = FeedForward(embed_dims, ffn_dims, dropout)
        self.norms = nn.ModuleList(nn.LayerNorm(embed_dims)
                                   for _ in range(3))

    def forward(self, query, pos, reference, bev_xy, bev_size, feats, K,
                cam2ego, image_size):
        batch, _, channels = query.shape
        bev = query.transpose(1, 2).reshape(batch, channels, *bev_size)
        query = self.norms[0](query + self.self_attn(
            query, reference, bev, query_pos=pos))
        query = self.norms[1](query + self.cross_attn(
            query, bev_xy, feats, K, cam2ego, image_size, query_pos=pos))
        return self.norms[2](query + self.ffn(query))


@MODELS.register_module()
class BEVFormerEncoder(BaseModule):
    """Lifts camera features to a BEV feature map.

    The grid has W cells along ego x (columns, x_min first) and H along
    ego y (rows, y_min first), covering the x-y perception range.

    Args:
        embed_dims (int): channels C (the camera features' too).
        bev_size (Sequence[int]): (H, W) cells.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        num_layers (int): encoder layers.
        num_heads (int): attention heads.
        num_points (int): sampling points per head of the BEV
            self-attention.
        heights (Sequence[float], optional): pillar anchor heights, ego z,
            metres (default: 4 heights spread over the z range).
        kernel_size (Sequence[int]): (kh, kw) of the height-kernel
            attention.
        num_cams (int): cameras read per BEV query.
        ffn_dims (int): hidden channels of the FFN.
        dropout (float): dropout.
        chunk_size (int, optional): BEV queries the cross-attention samples
            at a time (bounds memory; see :class:`HeightKernelAttention`).
    """

    def __init__(self,
                 embed_dims: int = 256,
                 bev_size: Sequence[int] = (100, 200),
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 num_layers: int = 3,
                 num_heads: int = 8,
                 num_points: int = 4,
                 heights: Optional[Sequence[float]] = None,
                 kernel_size: Sequence[int] = (2, 4),
                 num_cams: int = 2,
                 ffn_dims: int = 512,
                 dropout: float = 0.1,
                 chunk_size: Optional[int] = None,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        self.bev_size = tuple(bev_size)
        rows, cols = self.bev_size
        if heights is None:
            z_min, z_max = pc_range[2], pc_range[5]
            step = (z_max - z_min) / 4
            heights = [z_min + step * (i + 0.5) for i in range(4)]
        self.queries = nn.Embedding(rows * cols, embed_dims)
        self.pos = nn.Embedding(rows * cols, embed_dims)
        self.layers = nn.ModuleList(
            _EncoderLayer(embed_dims, num_heads, num_points, heights,
                          kernel_size, num_cams, ffn_dims, dropout,
                          chunk_size)
            for _ in range(num_layers))
        v, u = torch.meshgrid(
            (torch.arange(rows) + 0.5) / rows,
            (torch.arange(cols) + 0.5) / cols, indexing='ij')
        reference = torch.stack([u, v], -1).reshape(-1, 2)
        low = torch.tensor(pc_range[:2], dtype=torch.float32)
        high = torch.tensor(pc_range[3:5], dtype=torch.float32)
        self.register_buffer('reference', reference, persistent=False)
        self.register_buffer('bev_xy', low + reference * (high - low),
                             persistent=False)

    def forward(self, feats: torch.Tensor, K: torch.Tensor,
                cam2ego: torch.Tensor,
                image_size: Sequence[int]) -> torch.Tensor:
        """Args:
            feats (Tensor): (B, N, C, h, w) features of N cameras.
            K (Tensor): (B, N, 3, 3) intrinsics, image pixels.
            cam2ego (Tensor): (B, N, 4, 4) camera to ego transforms.
            image_size (Sequence[int]): (H, W) of the images, pixels.

        Returns:
            Tensor: (B, C, H_bev, W_bev) BEV features.
        """
        batch = feats.shape[0]
        query = self.queries.weight.expand(batch, -1, -1)
        pos = self.pos.weight.expand(batch, -1, -1)
        reference = self.reference.expand(batch, -1, -1)
        for layer in self.layers:
            query = layer(query, pos, reference, self.bev_xy, self.bev_size,
                          feats, K, cam2ego, image_size)
        return query.transpose(1, 2).reshape(batch, -1, *self.bev_size)
