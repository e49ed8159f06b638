"""HeightKernelAttention: BEV queries read image features at their pillar
points (MapQR's GKT-h), in pure PyTorch."""
from typing import Optional, Sequence

import torch
import torch.nn.functional as F
from torch import nn
from torch.utils.checkpoint import checkpoint

from ...geometry import project_points

__all__ = ['HeightKernelAttention']


class HeightKernelAttention(nn.Module):
    """Cross-attention from BEV queries to multi-camera features.

    Each query's pillar has Z points above its cell, at anchor heights plus
    learned per-query offsets (``height_refine``). Each point is projected
    into the cameras and reads a fixed kh x kw grid of feature cells
    around its projection; per head, softmax weights over the Z x kh x kw
    samples (no learned offsets) combine them. Each query reads the S
    cameras that see most of its pillar, and averages over those that see
    it at all (samples outside an image count zero).

    Args:
        embed_dims (int): channels C.
        num_heads (int): heads M.
        heights (Sequence[float]): the Z anchor heights, ego z, metres.
        kernel_size (Sequence[int]): (kh, kw) sampling grid, feature cells.
        num_cams (int): cameras S read per query.
        height_refine (bool): learn per-query height offsets (metres).
        min_depth (float): points nearer than this (metres, along the
            optical axis) are not seen.
        dropout (float): dropout on the output.
        chunk_size (int, optional): queries sampled at a time, to bound
            memory (with gradient checkpointing in training); None: all.
    """

    def __init__(self,
                 embed_dims: int = 256,
                 num_heads: int = 8,
                 heights: Sequence[float] = (-2.0, -1.0, 0.0, 1.0),
                 kernel_size: Sequence[int] = (2, 4),
                 num_cams: int = 2,
                 height_refine: bool = True,
                 min_depth: float = 0.1,
                 dropout: float = 0.1,
                 chunk_size: Optional[int] = None):
        super().__init__()
        if embed_dims % num_heads:
            raise ValueError(f'embed_dims {embed_dims} is not divisible by '
                             f'num_heads {num_heads}')
        self.num_heads, self.num_cams = num_heads, num_cams
        self.min_depth, self.chunk_size = min_depth, chunk_size
        self.register_buffer('heights', torch.tensor(heights,
                                                     dtype=torch.float32),
                             persistent=False)
        kh, kw = kernel_size
        dy, dx = torch.meshgrid(torch.arange(kh) - (kh - 1) / 2,
                                torch.arange(kw) - (kw - 1) / 2,
                                indexing='ij')
        self.register_buffer('kernel', torch.stack([dx, dy], -1).reshape(
            -1, 2).float(), persistent=False)
        num_samples = len(heights) * kh * kw
        self.height_offsets = (nn.Linear(embed_dims, len(heights))
                               if height_refine else None)
        self.weights = nn.Linear(embed_dims, num_heads * num_samples)
        self.value_proj = nn.Linear(embed_dims, embed_dims)
        self.output_proj = nn.Linear(embed_dims, embed_dims)
        self.dropout = nn.Dropout(dropout)
        if self.height_offsets is not None:
            nn.init.zeros_(self.height_offsets.weight)
            nn.init.zeros_(self.height_offsets.bias)
        nn.init.zeros_(self.weights.weight)
        nn.init.zeros_(self.weights.bias)

    def pillar_points(self, query: torch.Tensor,
                      bev_xy: torch.Tensor) -> torch.Tensor:
        """The pillar points of each query.

        Args:
            query (Tensor): (B, Q, C) queries (with position).
            bev_xy (Tensor): (Q, 2) cell centres, ego x and y, metres.

        Returns:
            Tensor: (B, Q, Z, 3) points, ego frame, metres.
        """
        batch, queries = query.shape[:2]
        z = self.heights.expand(batch, queries, -1)
        if self.height_offsets is not None:
            z = z + self.height_offsets(query)
        xy = bev_xy.expand(batch, queries, 2)[:, :, None].expand(
            -1, -1, z.shape[-1], -1)
        return torch.cat([xy, z[..., None]], -1)

    def forward(self, query: torch.Tensor, bev_xy: torch.Tensor,
                feats: torch.Tensor, K: torch.Tensor, cam2ego: torch.Tensor,
                image_size: Sequence[int],
                query_pos: Optional[torch.Tensor] = None) -> torch.Tensor:
        """Args:
            query (Tensor): (B, Q, C) BEV queries.
            bev_xy (Tensor): (Q, 2) their cell centres, ego x, y, metres.
            feats (Tensor): (B, N, C, h, w) features of the N cameras.
            K (Tensor): (B, N, 3, 3) intrinsics, image pixels.
            cam2ego (Tensor): (B, N, 4, 4) camera to ego transforms.
            image_size (Sequence[int]): (H, W) of the images, pixels.
            query_pos (Tensor, optional): (B, Q, C) added to the query for
                the heights and weights.

        Returns:
            Tensor: (B, Q, C) attended features (projected, dropout
            applied; no residual).
        """
        batch, queries, channels = query.shape
        num_cams, height, width = feats.shape[1], feats.shape[3], \
            feats.shape[4]
        q = query if query_pos is None else query + query_pos
        points = self.pillar_points(q, bev_xy)
        num_z = points.shape[2]
        uv, depth = project_points(points.reshape(batch, 1, -1, 3), K,
                                   cam2ego)
        cells = _pixels_to_cells(uv, image_size, (height, width))
        seen = (depth > self.min_depth) & _inside(cells, width, height)
        seen = seen.view(batch, num_cams, queries, num_z)
        # the S cameras seeing most of each pillar: (B, S, Q)
        cams = seen.sum(-1).topk(min(self.num_cams, num_cams), dim=1)[1]
        cells = cells.view(batch, num_cams, queries, num_z, 2).gather(
            1, cams[..., None, None].expand(-1, -1, -1, num_z, 2))
        seen = seen.gather(1, cams[..., None].expand(-1, -1, -1, num_z))
        cells = cells[..., None, :] + self.kernel  # (B, S, Q, Z, k, 2)
        valid = seen[..., None] & _inside(cells, width, height)
        # all cameras side by side in one map; x clamped inside its camera
        x = cells[..., 0].clamp(0, width - 1) + width * cams[
            ..., None, None]
        grid = torch.stack([(x + 0.5) / (num_cams * width),
                            (cells[..., 1] + 0.5) / height], -1) * 2 - 1
        value = self.value_proj(feats.permute(0, 1, 3, 4, 2))
        atlas = value.permute(0, 4, 2, 1, 3).reshape(
            batch, channels, height, num_cams * width)
        grid = grid.flatten(3, 4)  # (B, S, Q, Z k, 2)
        valid = valid.flatten(3, 4)
        chunk = self.chunk_size or queries
        outs = []
        for start in range(0, queries, chunk):
            part = slice(start, start + chunk)
            args = (atlas, grid[:, :, part], valid[:, :, part], q[:, part])
            if torch.is_grad_enabled() and chunk < queries:
                outs.append(checkpoint(self._attend, *args,
                                       use_reentrant=False))
            else:
                outs.append(self._attend(*args))
        out = torch.cat(outs, 1)
        return self.dropout(self.output_proj(out))

    def _attend(self, atlas, grid, valid, query):
        """Weighted samples of one chunk of queries.

        Args:
            atlas (Tensor): (B, C, h, N w) the cameras' values side by side.
            grid (Tensor): (B, S, Q, Z k, 2) sampling locations in
                ``grid_sample`` units.
            valid (Tensor): (B, S, Q, Z k) which samples fall on an image.
            query (Tensor): (B, Q, C) the queries (with position).

        Returns:
            Tensor: (B, Q, C) the features (before the output projection).
        """
        batch, cams, queries, samples = valid.shape
        channels, heads = atlas.shape[1], self.num_heads
        sampled = F.grid_sample(
            atlas, grid.reshape(batch, cams * queries, samples, 2),
            mode='bilinear', padding_mode='zeros', align_corners=False)
        sampled = sampled.view(batch, heads, channels // heads, cams,
                               queries, samples)
        weights = self.weights(query).view(batch, queries, heads,
                                           samples).softmax(-1)
        weights = weights.permute(0, 2, 1, 3)[:, :, None] * valid[:, None]
        out = torch.einsum('bmdsqk,bmsqk->bqmd', sampled, weights)
        hits = valid.any(-1).sum(1).clamp_min(1)  # (B, Q) cameras seeing
        return out.reshape(batch, queries, channels) / hits[..., None]


def _pixels_to_cells(uv: torch.Tensor, image_size: Sequence[int],
                     feat_size: Sequence[int]) -> torch.Tensor:
    """Image pixel coordinates (..., 2) to feature cell coordinates
    (pixel-centre conventions; each cell covers stride x stride pixels).

    Raises:
        ValueError: the features do not tile the image with one integer
            stride (pad the images: ``MapDataPreprocessor``'s
            ``pad_size_divisor``).
    """
    (image_h, image_w), (feat_h, feat_w) = image_size, feat_size
    if image_h % feat_h or image_w % feat_w or \
            image_h // feat_h != image_w // feat_w:
        raise ValueError(
            f'features of {feat_w}x{feat_h} do not tile images of '
            f'{image_w}x{image_h} with one integer stride; pad the images '
            'to a multiple of the backbone stride (MapDataPreprocessor '
            'pad_size_divisor)')
    return (uv + 0.5) / (image_h // feat_h) - 0.5


def _inside(cells: torch.Tensor, width: int, height: int) -> torch.Tensor:
    """Whether (x, y) cell coordinates (..., 2) fall on the map."""
    return ((cells[..., 0] > -0.5) & (cells[..., 0] < width - 0.5) &
            (cells[..., 1] > -0.5) & (cells[..., 1] < height - 0.5))
