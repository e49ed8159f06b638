"""Image files read with checks: a missing, truncated or corrupt file is an
error that names it (OpenCV alone returns None, or silently decodes the
readable part of a truncated JPEG)."""
import os.path as osp

import cv2
import numpy as np

__all__ = ['read_image']

_TRAILERS = {b'\xff\xd8': b'\xff\xd9', b'\x89P': b'IEND\xaeB`\x82'}


def read_image(path: str, color: bool = True) -> np.ndarray:
    """Reads a JPEG or PNG file.

    Args:
        path (str): the file.
        color (bool): True: (H, W, 3) uint8 RGB; False: the stored array
            unchanged (e.g. (H, W) uint8 or uint16 label masks).

    Returns:
        ndarray

    Raises:
        FileNotFoundError: no such file.
        ValueError: the file is truncated or not a decodable image.
    """
    if not osp.isfile(path):
        raise FileNotFoundError(f'image file not found: {path}')
    with open(path, 'rb') as f:
        data = f.read()
    trailer = _TRAILERS.get(data[:2])
    if trailer is None:
        raise ValueError(f'{path}: not a JPEG or PNG file')
    if not data.rstrip(b'\x00').endswith(trailer):
        raise ValueError(f'{path}: truncated image file')
    image = cv2.imdecode(np.frombuffer(data, np.uint8),
                         cv2.IMREAD_COLOR if color else cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError(f'{path}: corrupt image file')
    return image[..., ::-1].copy() if color else image
