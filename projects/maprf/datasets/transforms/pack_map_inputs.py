"""PackMapInputs: a sample-contract dict to a map model's inputs."""
from typing import Optional, Sequence

import cv2
import numpy as np
import torch

from ...geometry import scale_intrinsics
from ...registry import TRANSFORMS
from ...structures import NO_CLASS, MapSample

__all__ = ['PackMapInputs', 'resize_semantic']


def resize_semantic(semantic: np.ndarray, size: Sequence[int]) -> np.ndarray:
    """2D class labels resized so that thin lines survive: nearest, then,
    where the labels shrink, every labelled pixel is also written into the
    pixel that holds its centre (dividers over crossings over boundaries,
    the labels' draw order).

    Args:
        semantic (ndarray): (H, W) uint8 class ids, 255 none.
        size (Sequence[int]): (H', W') the new size, pixels.

    Returns:
        ndarray: (H', W') uint8.
    """
    new_h, new_w = (int(v) for v in size)
    height, width = semantic.shape
    out = cv2.resize(semantic, (new_w, new_h),
                     interpolation=cv2.INTER_NEAREST)
    if new_h < height or new_w < width:
        rows, cols = np.nonzero(semantic != NO_CLASS)
        order = np.argsort(-semantic[rows, cols].astype(np.int64),
                           kind='stable')
        rows, cols = rows[order], cols[order]
        out[((rows + 0.5) * new_h / height).astype(np.int64),
            ((cols + 0.5) * new_w / width).astype(np.int64)] = \
            semantic[rows, cols]
    return out


def _check_field_of_view(K, label_K, image_size, label_size, where):
    """Raises unless the labels are the image's camera at another
    resolution (their intrinsics the image's, scaled)."""
    (height, width), (label_h, label_w) = image_size, label_size
    expected = scale_intrinsics(torch.as_tensor(K, dtype=torch.float64),
                                label_w / width, label_h / height)
    if not torch.allclose(expected, torch.as_tensor(label_K,
                                                    dtype=torch.float64),
                          rtol=1e-4, atol=1e-3):
        raise ValueError(
            f'{where}: the 2D labels ({label_w}x{label_h}, label_K '
            f'{np.round(np.asarray(label_K), 2).tolist()}) do not cover '
            f'the image\'s field of view ({width}x{height}, K scaled: '
            f'{np.round(expected.numpy(), 2).tolist()})')


@TRANSFORMS.register_module()
class PackMapInputs:
    """Stacks a frame's camera images and packs the rest as a
    :class:`MapSample`.

    Args:
        image_size (Sequence[int], optional): (H, W) to resize every image
            to, the intrinsics scaled to match; None keeps the sizes,
            which must then agree across cameras.
        label_size (Sequence[int], optional): (H, W) to resize every
            camera's 2D class labels to (:func:`resize_semantic`); None
            keeps the labels' own size (e.g. the cameras' native
            resolution, larger than the images), which must then agree
            across cameras. The labels must show the image's field of
            view (their ``label_K`` the image's ``K`` scaled); they are
            not resized with the images.
    """

    def __init__(self, image_size: Optional[Sequence[int]] = None,
                 label_size: Optional[Sequence[int]] = None):
        self.image_size = None if image_size is None else tuple(image_size)
        self.label_size = None if label_size is None else tuple(label_size)

    def __call__(self, sample: dict) -> dict:
        """Args:
            sample (dict): the sample contract of one frame (images
                loaded).

        Returns:
            dict: ``inputs`` (N, 3, H, W) uint8 RGB and ``data_samples``
            (:class:`MapSample`; ``semantic`` (N, H', W') at the labels'
            size or ``label_size``).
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
            if semantic is not None:
                labels = labels2d[i]['semantic']
                _check_field_of_view(K, cam.get('label_K', cam['K']),
                                     (height, width), labels.shape,
                                     f'{sample["token"]} {cam["name"]}')
                if self.label_size is not None and \
                        labels.shape != self.label_size:
                    labels = resize_semantic(labels, self.label_size)
                semantic.append(labels)
            if self.image_size is not None and (height, width) != \
                    self.image_size:
                new_h, new_w = self.image_size
                image = cv2.resize(image, (new_w, new_h),
                                   interpolation=cv2.INTER_AREA)
                K = scale_intrinsics(K, new_w / width, new_h / height)
            images.append(image)
            Ks.append(K)
        sizes = {image.shape[:2] for image in images}
        if len(sizes) != 1:
            raise ValueError(f'{sample["token"]}: camera images differ in '
                             f'size {sorted(sizes)}; set PackMapInputs('
                             'image_size=...)')
        if semantic is not None and len({s.shape for s in semantic}) != 1:
            raise ValueError(f'{sample["token"]}: 2D labels differ in size '
                             f'{sorted({s.shape for s in semantic})}; set '
                             'PackMapInputs(label_size=...)')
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
