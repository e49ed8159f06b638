"""MapDataPreprocessor: batches multi-camera images for a map model."""
from typing import Sequence

import torch
import torch.nn.functional as F
from mmengine.model import BaseDataPreprocessor

from ...registry import MODELS

__all__ = ['MapDataPreprocessor']


@MODELS.register_module()
class MapDataPreprocessor(BaseDataPreprocessor):
    """Stacks the frames' (N, 3, H, W) uint8 images into a (B, N, 3, H, W)
    float batch normalized by ``mean`` and ``std``, on the model's device,
    zero-padded at the bottom and right to a multiple of
    ``pad_size_divisor`` (the intrinsics stay valid), so that each feature
    cell covers a whole number of pixels. The :class:`MapSample` data
    samples pass through unchanged (on CPU).

    Args:
        mean (Sequence[float]): RGB mean, 0-255 units.
        std (Sequence[float]): RGB standard deviation, 0-255 units.
        pad_size_divisor (int): pad H and W to a multiple of this (the
            backbone's largest stride; 1: no padding).
    """

    def __init__(self,
                 mean: Sequence[float] = (123.675, 116.28, 103.53),
                 std: Sequence[float] = (58.395, 57.12, 57.375),
                 pad_size_divisor: int = 32):
        super().__init__()
        self.pad_size_divisor = pad_size_divisor
        self.register_buffer('mean', torch.tensor(mean).view(1, 1, 3, 1, 1),
                             persistent=False)
        self.register_buffer('std', torch.tensor(std).view(1, 1, 3, 1, 1),
                             persistent=False)

    def forward(self, data: dict, training: bool = False) -> dict:
        """Args:
            data (dict): ``inputs`` (B (N, 3, H, W) uint8 tensors) and
                ``data_samples`` (B MapSample).
            training (bool): unused (no batch augmentation).

        Returns:
            dict: ``inputs`` (B, N, 3, H', W') float (H', W' padded) and
            ``data_samples``.
        """
        images = data['inputs']
        shapes = {tuple(image.shape) for image in images}
        if len(shapes) != 1:
            tokens = [s.token for s in data['data_samples']]
            raise ValueError(f'frames {tokens} have different camera '
                             f'stacks {sorted(shapes)}; all frames of a '
                             'batch need the same cameras and image size')
        inputs = torch.stack(list(images)).to(self.device).float()
        inputs = (inputs - self.mean) / self.std
        height, width = inputs.shape[-2:]
        divisor = self.pad_size_divisor
        pad_h, pad_w = -height % divisor, -width % divisor
        if pad_h or pad_w:
            inputs = F.pad(inputs, (0, pad_w, 0, pad_h))
        return dict(inputs=inputs, data_samples=data['data_samples'])
