"""ResNet backbone written in the project; its state-dict keys are
torchvision's (``conv1``, ``bn1``, ``layer1.0.conv1``, ...,
``layerN.0.downsample.{0,1}``), so a local torchvision checkpoint loads
through ``init_cfg=dict(type='Pretrained', checkpoint=PATH)``. A smaller
``base_channels`` gives the CPU variants."""
from typing import Optional, Sequence

import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS

__all__ = ['ResNet']


class _BasicBlock(nn.Module):
    expansion = 1

    def __init__(self, inplanes, planes, stride=1, downsample=None):
        super().__init__()
        self.conv1 = nn.Conv2d(inplanes, planes, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.relu = nn.ReLU(inplace=True)
        self.downsample = downsample

    def forward(self, x):
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        return self.relu(self.bn2(self.conv2(out)) + identity)


class _Bottleneck(nn.Module):
    expansion = 4

    def __init__(self, inplanes, planes, stride=1, downsample=None):
        super().__init__()
        self.conv1 = nn.Conv2d(inplanes, planes, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, stride, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.conv3 = nn.Conv2d(planes, planes * 4, 1, bias=False)
        self.bn3 = nn.BatchNorm2d(planes * 4)
        self.relu = nn.ReLU(inplace=True)
        self.downsample = downsample

    def forward(self, x):
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.relu(self.bn2(self.conv2(out)))
        return self.relu(self.bn3(self.conv3(out)) + identity)


_SETTINGS = {18: (_BasicBlock, (2, 2, 2, 2)), 34: (_BasicBlock, (3, 4, 6, 3)),
             50: (_Bottleneck, (3, 4, 6, 3)),
             101: (_Bottleneck, (3, 4, 23, 3))}


@MODELS.register_module()
class ResNet(BaseModule):
    """ResNet (He et al., 2016) returning the feature maps of chosen stages.

    Args:
        depth (int): 18, 34, 50 or 101.
        base_channels (int): channels of the stem and of the first stage's
            blocks (64 in the standard networks; torchvision-compatible
            only then).
        out_indices (Sequence[int]): stages to return, 0 (C2, stride 4) to
            3 (C5, stride 32).
        frozen_stages (int): stages (and the stem) kept frozen, -1 none.
        norm_eval (bool): keep BatchNorm layers in eval mode in training.

    Pretrained weights: ``init_cfg=dict(type='Pretrained',
    checkpoint='resnet50.pth')`` (a local torchvision file; its ``fc`` keys
    are ignored).
    """

    def __init__(self,
                 depth: int = 50,
                 base_channels: int = 64,
                 out_indices: Sequence[int] = (3, ),
                 frozen_stages: int = -1,
                 norm_eval: bool = False,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        if depth not in _SETTINGS:
            raise ValueError(f'depth must be one of {sorted(_SETTINGS)}, got '
                             f'{depth}')
        if not out_indices or not set(out_indices) <= {0, 1, 2, 3}:
            raise ValueError(f'out_indices must be stages 0 to 3, got '
                             f'{out_indices}')
        block, layers = _SETTINGS[depth]
        self.out_indices = tuple(out_indices)
        self.frozen_stages = frozen_stages
        self.norm_eval = norm_eval
        self.conv1 = nn.Conv2d(3, base_channels, 7, 2, 3, bias=False)
        self.bn1 = nn.BatchNorm2d(base_channels)
        self.relu = nn.ReLU(inplace=True)
        self.maxpool = nn.MaxPool2d(3, 2, 1)
        inplanes = base_channels
        self.out_channels = []
        for i, blocks in enumerate(layers):
            planes = base_channels * 2**i
            stride = 1 if i == 0 else 2
            downsample = None
            if stride != 1 or inplanes != planes * block.expansion:
                downsample = nn.Sequential(
                    nn.Conv2d(inplanes, planes * block.expansion, 1, stride,
                              bias=False),
                    nn.BatchNorm2d(planes * block.expansion))
            stage = [block(inplanes, planes, stride, downsample)]
            inplanes = planes * block.expansion
            stage += [block(inplanes, planes) for _ in range(1, blocks)]
            self.add_module(f'layer{i + 1}', nn.Sequential(*stage))
            self.out_channels.append(inplanes)
        self._freeze()

    def _freeze(self):
        parts = ([self.conv1, self.bn1] if self.frozen_stages >= 0 else [])
        parts += [getattr(self, f'layer{i + 1}')
                  for i in range(max(self.frozen_stages, 0))]
        for part in parts:
            part.eval()
            for param in part.parameters():
                param.requires_grad = False

    def train(self, mode: bool = True):
        super().train(mode)
        self._freeze()
        if mode and self.norm_eval:
            for module in self.modules():
                if isinstance(module, nn.BatchNorm2d):
                    module.eval()
        return self

    def forward(self, images: torch.Tensor) -> tuple:
        """Feature maps of the chosen stages.

        Args:
            images (Tensor): (B, 3, H, W) normalized images.

        Returns:
            tuple[Tensor]: (B, C_i, H / s_i, W / s_i) per ``out_indices``,
            strides 4, 8, 16, 32.
        """
        x = self.maxpool(self.relu(self.bn1(self.conv1(images))))
        outs = []
        for i in range(4):
            x = getattr(self, f'layer{i + 1}')(x)
            if i in self.out_indices:
                outs.append(x)
        return tuple(outs)
