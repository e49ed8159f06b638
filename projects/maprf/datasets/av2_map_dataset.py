"""AV2MapDataset: a split of Argoverse 2, converted by
``tools/create_data.py av2`` (see docs/datasets.md)."""
import os.path as osp
from typing import Optional, Sequence

from ..registry import DATASETS
from .base_map_dataset import BaseMapDataset

__all__ = ['AV2MapDataset']


@DATASETS.register_module()
class AV2MapDataset(BaseMapDataset):
    """A split of a converted Argoverse 2 data root (sample contract of
    :class:`BaseMapDataset`): 7 ring cameras per frame, frames at the
    LiDAR sweeps (10 Hz), tokens ``<log_id>/<frame>``.

    Args:
        data_root (str): the converted data root.
        split (str): the split, e.g. 'train' or 'val' (or a split of the
            split file it was converted with).
        label_file (str, optional): a label set for ``labels3d``.
        label_generator (dict, optional): makes ``label_file`` on first
            use (see :class:`BaseMapDataset`).
        num_points (int): points per element of ``labels3d``.
        load_images (bool): load the images (False: their paths, e.g. for
            a root converted without images).
        load_labels2d (bool): load the 2D labels.
        pipeline (Sequence): transforms.
        test_mode (bool): mmengine's test mode.
    """

    def __init__(self,
                 data_root: str,
                 split: str = 'train',
                 label_file: Optional[str] = None,
                 label_generator: Optional[dict] = None,
                 num_points: int = 20,
                 load_images: bool = True,
                 load_labels2d: bool = True,
                 pipeline: Sequence = (),
                 test_mode: bool = False):
        info_file = osp.join('infos', f'{split}.json')
        if not osp.isfile(osp.join(data_root, info_file)):
            raise FileNotFoundError(
                f'info file not found: {osp.join(data_root, info_file)} '
                '(convert Argoverse 2 first: python tools/create_data.py '
                'av2 --root ROOT --out DATA_ROOT)')
        super().__init__(
            data_root, info_file, label_file=label_file,
            label_generator=label_generator, num_points=num_points,
            load_images=load_images, load_labels2d=load_labels2d,
            pipeline=pipeline, test_mode=test_mode)

