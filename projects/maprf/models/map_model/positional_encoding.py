"""Sine positional encoding of normalized coordinates (DETR style)."""
import math

import torch

__all__ = ['sine_embedding']


def sine_embedding(coords: torch.Tensor, num_feats: int = 128,
                   temperature: float = 10000.0) -> torch.Tensor:
    """Sine and cosine bands of each coordinate, concatenated per axis.

    Args:
        coords (Tensor): (..., A) coordinates normalized to [0, 1].
        num_feats (int): features per axis (even): num_feats / 2 sines and
            as many cosines, at frequencies ``2 pi / temperature^(2i /
            num_feats)``.
        temperature (float): the band temperature.

    Returns:
        Tensor: (..., A * num_feats) the encoding.
    """
    if num_feats % 2:
        raise ValueError(f'num_feats must be even, got {num_feats}')
    index = torch.arange(num_feats // 2, dtype=coords.dtype,
                         device=coords.device)
    bands = temperature**(2 * index / num_feats)
    angles = coords[..., None] * (2 * math.pi) / bands
    encoding = torch.cat([angles.sin(), angles.cos()], -1)
    return encoding.flatten(-2)
