"""ToyMapDataset: a seconds-to-train smoke world for the runner plumbing.

Each frame holds one element of each class (a divider and a boundary as
curved, sloped open polylines across the range, a ped crossing as a closed
rectangle), and its input is a noisy 12-number description of them. It
exercises training, checkpoints, resuming, distributed runs and the
Chamfer-AP metric without images; the real worlds are the synthetic and real
datasets.
"""
import os.path as osp

import numpy as np
import torch
from torch.utils.data import Dataset

from ..registry import DATASETS
from ..structures import (GT_MARKER, MAP_CLASSES, MapElements, MapJSONSample,
                          dump_map_json, resample_polylines)

__all__ = ['ToyMapDataset']

_SPLITS = {'train': 0, 'val': 1, 'test': 2}


def _curve(y0, slope, curvature, z0, num_points):
    x = np.linspace(-30.0, 30.0, num_points)
    y = np.clip(y0 + slope * x + curvature * x * x, -15.0, 15.0)
    return np.stack([x, y, z0 + 0.02 * x], axis=1)


def _rectangle(cx, cy, width, length, num_points):
    corners = np.array([[cx - width / 2, cy - length / 2, 0.0],
                        [cx + width / 2, cy - length / 2, 0.0],
                        [cx + width / 2, cy + length / 2, 0.0],
                        [cx - width / 2, cy + length / 2, 0.0]])
    ring = np.concatenate([corners, corners[:1]])
    return resample_polylines(ring[None], num_points)[0]


@DATASETS.register_module()
class ToyMapDataset(Dataset):
    """Frames of three parametric map elements with noisy descriptions.

    Frames are drawn from ``seed`` and the split, so train and val never
    share a frame. On first use the split's GT file
    ``data_root/gt/<split>.json`` is written (atomically) for the metric.

    Args:
        data_root (str): folder of the GT files.
        split (str): 'train', 'val' or 'test'.
        num_frames (int): frames in the split.
        frames_per_scene (int): frames per token scene.
        num_points (int): points per element, P.
        noise (float): standard deviation of the input noise.
        seed (int): world seed.
    """

    metainfo = dict(classes=MAP_CLASSES)

    def __init__(self,
                 data_root: str,
                 split: str = 'train',
                 num_frames: int = 256,
                 frames_per_scene: int = 16,
                 num_points: int = 20,
                 noise: float = 0.05,
                 seed: int = 0):
        if split not in _SPLITS:
            raise ValueError(f'split must be one of {list(_SPLITS)}, got '
                             f'{split!r}')
        self.split = split
        self.gt_file = osp.join(data_root, 'gt', f'{split}.json')
        self.frames = [
            self._frame(np.random.default_rng([seed, _SPLITS[split], i]),
                        num_points, noise) for i in range(num_frames)
        ]
        self.tokens = [
            f'toy_{split}_{i // frames_per_scene:03d}/'
            f'{i % frames_per_scene:03d}' for i in range(num_frames)
        ]
        if not osp.exists(self.gt_file):
            dump_map_json(
                self.gt_file,
                (MapJSONSample.from_elements(token, elements)
                 for token, (_, elements) in zip(self.tokens, self.frames)),
                meta={'source': f'ToyMapDataset(seed={seed}, split='
                      f'{split!r})', GT_MARKER: True},
                with_scores=False)

    @staticmethod
    def _frame(rng, num_points, noise):
        divider = (rng.uniform(-10, 10), rng.uniform(-0.1, 0.1),
                   rng.uniform(-3e-3, 3e-3), rng.uniform(-0.5, 0.5))
        boundary = (rng.uniform(-14, 14), rng.uniform(-0.1, 0.1),
                    rng.uniform(-3e-3, 3e-3), rng.uniform(-0.5, 0.5))
        crossing = (rng.uniform(-20, 20), rng.uniform(-8, 8),
                    rng.uniform(3, 6), rng.uniform(6, 12))
        points = np.stack([
            _curve(*divider, num_points),
            _rectangle(*crossing, num_points),
            _curve(*boundary, num_points)
        ])
        scale = np.array([10, 0.1, 3e-3, 0.5] * 2 + [20, 8, 6, 12])
        features = np.array(divider + boundary + crossing) / scale
        features = features + rng.normal(0, noise, size=features.shape)
        return (features.astype(np.float32),
                MapElements(np.arange(len(MAP_CLASSES)), points))

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, index: int) -> dict:
        """Returns ``inputs`` (12,) float32 and ``data_samples`` with the
        frame's ``token`` and its elements ``labels3d``."""
        features, elements = self.frames[index]
        return dict(
            inputs=torch.from_numpy(features),
            data_samples=dict(token=self.tokens[index], labels3d=elements))
