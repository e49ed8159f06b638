"""PackMapInputs: a sample-contract dict to a map model's inputs."""
from typing import Optional, Sequence

import cv2
import numpy as np
import torch

from ...geometry import scale_intrinsics
from ...registry import TRANSFORMS
from ...structures import MapSample

__all__ = ['PackMapInputs']


@TRANSFORMS.register_module()
class PackMapInputs:
    """Stacks a frame's camera images and packs the rest as a
    :class:`MapSample`.

    Args:
        image_size (Sequence[int], optional): (H, W) to resize every image
            (and its 2D labels, nearest) to, the intrinsics scaled to match;
            None keeps the sizes, which must then agree across cameras.
    """

    def __init__(self, image_size: Optional[Sequence[int]] = None):
        self.image_size = None if image_size is None else tuple(image_size)

    def __call__(self, sample: dict) -> dict:
        """Args:
            sample (dict): the sample contract of one frame (images
                loaded).

        Returns:
            dict: ``inputs`` (N, 3, H, W) uint8 RGB and ``data_samples``
            (:class:`MapSample`).
        """
        images, Ks = [], []
        labels2d = sample.get('labels2d')
        semantic = [] if labels2d and isinstance(labels2d[0]['semantic'],
                                                 np.ndarray) else None
        for i, cam in enumerate(sample['cams']):
            image, K = cam['image'], torch.as_tensor(cam['K'])
            if not isinstance(image, np.ndarray):
                raise TypeError(f'{sample["token"]} {cam["name"]}: '
                                'PackMapInputs needs loaded images')
            height, width = image.shape[:2]
            labels = None if semantic is None else labels2d[i]['semantic']
            if self.image_size is not None and (height, width) != \
                    self.image_size:
                new_h, new_w = self.image_size
                image = cv2.resize(image, (new_w, new_h),
                                   interpolation=cv2.INTER_AREA)
                K = scale_intrinsics(K, new_w / width, new_h / height)
                if labels is not None:
                    labels = cv2.resize(labels, (new_w, new_h),
                                        interpolation=cv2.INTER_NEAREST)
            images.append(image)
            Ks.append(K)
            if semantic is not None:
                semantic.append(labels)
        sizes = {image.shape[:2] for image in images}
        if len(sizes) != 1:
            raise ValueError(f'{sample["token"]}: camera images differ in '
                             f'size {sorted(sizes)}; set PackMapInputs('
                             'image_size=...)')
        inputs = torch.from_numpy(np.stack(images)).permute(0, 3, 1, 2)
        data_sample = MapSample(
            token=sample['token'],
            K=torch.stack(Ks).float(),
            cam2ego=torch.as_tensor(
                np.stack([cam['cam2ego'] for cam in sample['cams']])).float(),
            image_size=sizes.pop(),
            labels3d=sample.get('labels3d'),
            semantic=None if semantic is None else torch.from_numpy(
                np.stack(semantic)))
        return dict(inputs=inputs.contiguous(), data_samples=data_sample)
