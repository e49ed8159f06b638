"""AV2MapDataset: a split of Argoverse 2, converted by
``tools/create_data.py av2`` (see docs/datasets.md)."""
import os.path as osp

from ..registry import DATASETS
from .base_map_dataset import BaseMapDataset

__all__ = ['AV2MapDataset']


@DATASETS.register_module()
class AV2MapDataset(BaseMapDataset):
    """A split of a converted Argoverse 2 data root (sample contract of
    :class:`BaseMapDataset`): 7 ring cameras per frame, frames at the
    LiDAR sweeps (10 Hz), tokens ``<log_id>/<frame>``. Every other keyword
    argument (``label_file``, ``label_expect``, ``min_label_coverage``,
    ``num_points``, ``load_images``, ``load_labels2d``, ``labels2d_dir``,
    ``labels2d_noise``, ``pipeline``, ``test_mode``) is
    :class:`BaseMapDataset`'s.

    Args:
        data_root (str): the converted data root.
        split (str): the split, e.g. 'train' or 'val' (or a split of the
            split file it was converted with).
    """

    def __init__(self, data_root: str, split: str = 'train', **kwargs):
        info_file = osp.join('infos', f'{split}.json')
        if not osp.isfile(osp.join(data_root, info_file)):
            raise FileNotFoundError(
                f'info file not found: {osp.join(data_root, info_file)} '
                '(convert Argoverse 2 first: python tools/create_data.py '
                'av2 --root ROOT --out DATA_ROOT)')
        super().__init__(data_root, info_file, **kwargs)
