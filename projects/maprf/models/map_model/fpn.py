"""FPN neck: lateral 1x1 convolutions, a top-down pathway and 3x3 output
convolutions (Lin et al., 2017), on the backbone levels it is given."""
from typing import Optional, Sequence

import torch
import torch.nn.functional as F
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS

__all__ = ['FPN']


@MODELS.register_module()
class FPN(BaseModule):
    """Feature pyramid over backbone levels (finest first).

    Args:
        in_channels (Sequence[int]): channels of each input level.
        out_channels (int): channels of every output level.
    """

    def __init__(self, in_channels: Sequence[int], out_channels: int = 256,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        if not in_channels:
            raise ValueError('in_channels must name at least one level')
        self.lateral_convs = nn.ModuleList(
            nn.Conv2d(c, out_channels, 1) for c in in_channels)
        self.fpn_convs = nn.ModuleList(
            nn.Conv2d(out_channels, out_channels, 3, padding=1)
            for _ in in_channels)

    def forward(self, features: Sequence[torch.Tensor]) -> tuple:
        """Pyramid levels of the same sizes as the inputs.

        Args:
            features (Sequence[Tensor]): (B, C_i, H_i, W_i) per level,
                finest first.

        Returns:
            tuple[Tensor]: (B, out_channels, H_i, W_i) per level.
        """
        if len(features) != len(self.lateral_convs):
            raise ValueError(f'FPN expects {len(self.lateral_convs)} levels, '
                             f'got {len(features)}')
        laterals = [conv(f) for conv, f in zip(self.lateral_convs, features)]
        for i in range(len(laterals) - 1, 0, -1):
            laterals[i - 1] = laterals[i - 1] + F.interpolate(
                laterals[i], size=laterals[i - 1].shape[-2:], mode='nearest')
        return tuple(conv(x) for conv, x in zip(self.fpn_convs, laterals))
