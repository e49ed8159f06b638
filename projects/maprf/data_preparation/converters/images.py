"""Camera images of a converted frame: written, linked or re-encoded.

A real camera's image that the network sees at the camera's full size and
with the lens distortion left in is a symbolic link to the dataset's JPEG;
otherwise it is read, undistorted (radial k1, k2, k3, OpenCV's model, same
K) and/or resized, and written as a JPEG.
"""
import os
import os.path as osp

import cv2
import numpy as np

from ...utils import read_image

__all__ = ['write_jpeg', 'place_image']


def write_jpeg(path: str, image: np.ndarray, quality: int) -> None:
    """Writes an RGB image as a JPEG (``OSError`` naming the file if that
    fails).

    Args:
        path (str): the file.
        image (ndarray): (H, W, 3) uint8 RGB.
        quality (int): JPEG quality, 0 to 100.
    """
    if not cv2.imwrite(path, image[..., ::-1],
                       [cv2.IMWRITE_JPEG_QUALITY, quality]):
        raise OSError(f'could not write {path}')


def place_image(src: str, dst: str, full_size, size, K: np.ndarray,
                distortion: np.ndarray, undistort: bool = False) -> None:
    """Puts the image of one camera at ``dst``.

    Args:
        src (str): the dataset's JPEG.
        dst (str): where the converted dataset wants it.
        full_size (Sequence[int]): (width, height) of the calibration,
            pixels; the JPEG must have it.
        size (Sequence[int]): (width, height) the network sees, pixels.
        K (ndarray): (3, 3) full-resolution intrinsics, pixels.
        distortion (ndarray): (3,) radial coefficients k1, k2, k3.
        undistort (bool): remove the lens distortion (keeping K).
    """
    full_size, size = tuple(map(int, full_size)), tuple(map(int, size))
    if size == full_size and not undistort:
        if not osp.isfile(src):
            raise FileNotFoundError(f'image file not found: {src}')
        os.symlink(osp.abspath(src), dst)
        return
    image = read_image(src)
    if image.shape[1::-1] != full_size:
        raise ValueError(f'{src}: the image is {image.shape[1]}x'
                         f'{image.shape[0]}, the calibration says '
                         f'{full_size[0]}x{full_size[1]}')
    if undistort:
        k1, k2, k3 = (float(v) for v in distortion)
        image = cv2.undistort(image, K, np.array([k1, k2, 0.0, 0.0, k3]))
    if size != full_size:
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    write_jpeg(dst, image, 95)
