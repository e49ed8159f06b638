"""SyntheticMapDataset: the embedded default world, made on first use."""
import os.path as osp
from typing import Dict, Optional

from mmengine.logging import print_log

from ..registry import DATASETS
from ..utils import process_rank
from .base_map_dataset import BaseMapDataset
from .converters import check_settings
from .synthetic import WorldSettings, create_synthetic, synthetic_meta

__all__ = ['SyntheticMapDataset']


@DATASETS.register_module()
class SyntheticMapDataset(BaseMapDataset):
    """A split of the synthetic world (sample contract of
    :class:`BaseMapDataset`).

    If ``data_root`` has no info file for the split yet, the whole dataset
    (every split in ``scenes``) is generated there first, from ``world``,
    ``scenes`` and ``seed`` (rank 0 of a distributed run; the others wait).
    Generation is resumable; a data root made with other settings is an
    error.

    Args:
        data_root (str): the dataset folder.
        split (str): 'train', 'val' or 'test'.
        world (dict, optional): :class:`WorldSettings` fields.
        scenes (dict, optional): scenes per split, default train 40, val 8.
        seed (int): the world seed.
        label_file (str, optional): a label set for ``labels3d``.
        label_expect (dict, optional): provenance it must record (see
            :meth:`BaseMapDataset.set_label_file`).
        min_label_coverage (float): least share of frames it must cover.
        supervised (bool): may train on the GT (see
            :class:`BaseMapDataset`).
        num_points (int): points per element of ``labels3d``.
        load_images (bool): load the images.
        load_labels2d (bool): load the 2D labels.
        labels2d_dir (str, optional): users' own 2D labels, read instead
            (see :class:`BaseMapDataset`).
        labels2d_noise (dict, optional): noise made on loading the 2D
            labels (see :class:`BaseMapDataset`).
        pipeline (Sequence): transforms.
        test_mode (bool): mmengine's test mode.
    """

    def __init__(self,
                 data_root: str = 'data/synthetic',
                 split: str = 'train',
                 world: Optional[dict] = None,
                 scenes: Optional[Dict[str, int]] = None,
                 seed: int = 0,
                 label_file: Optional[str] = None,
                 label_expect: Optional[dict] = None,
                 min_label_coverage: float = 0.9,
                 supervised: bool = False,
                 num_points: int = 20,
                 load_images: bool = True,
                 load_labels2d: bool = True,
                 labels2d_dir: Optional[str] = None,
                 labels2d_noise: Optional[dict] = None,
                 pipeline=(),
                 test_mode: bool = False):
        scenes = dict(scenes or dict(train=40, val=8))
        if split not in scenes:
            raise ValueError(f'split {split!r} is not among the scenes '
                             f'{scenes}')
        settings = WorldSettings(**(world or {}))
        check_settings(data_root, synthetic_meta(settings, scenes, seed))
        info_file = osp.join('infos', f'{split}.json')
        if not osp.exists(osp.join(data_root, info_file)):
            # before or inside a process group, shared by scene: no
            # process waits at a barrier while others generate
            rank, world_size = process_rank()
            print_log(f'Generating the synthetic world in {data_root} '
                      f'(first use, process {rank} of {world_size}): '
                      f'{scenes}', logger='current')
            create_synthetic(data_root, settings, scenes, seed,
                             progress=rank == 0, rank=rank,
                             world_size=world_size)
        super().__init__(data_root, info_file, label_file, label_expect,
                         min_label_coverage, supervised, num_points, load_images,
                         load_labels2d, labels2d_dir, labels2d_noise,
                         pipeline, test_mode)
