"""NuScenesMapDataset: a split of nuScenes, converted by
``tools/create_data.py nuscenes`` (see docs/datasets.md)."""
import os.path as osp

from ..registry import DATASETS
from .base_map_dataset import BaseMapDataset

__all__ = ['NuScenesMapDataset']


@DATASETS.register_module()
class NuScenesMapDataset(BaseMapDataset):
    """A split of a converted nuScenes data root (sample contract of
    :class:`BaseMapDataset`): 6 cameras per frame, frames at the samples
    (keyframes, 2 Hz), tokens ``<scene>/<frame>``, e.g.
    ``scene-0061/000``. Every other keyword argument (``label_file``,
    ``label_expect``, ``min_label_coverage``, ``num_points``,
    ``load_images``, ``load_labels2d``, ``labels2d_dir``,
    ``labels2d_noise``, ``pipeline``, ``test_mode``) is
    :class:`BaseMapDataset`'s.

    Args:
        data_root (str): the converted data root.
        split (str): the split, 'train' or 'val' (also for v1.0-mini), or
            a split of the split file it was converted with.
    """

    def __init__(self, data_root: str, split: str = 'train', **kwargs):
        info_file = osp.join('infos', f'{split}.json')
        if not osp.isfile(osp.join(data_root, info_file)):
            raise FileNotFoundError(
                f'info file not found: {osp.join(data_root, info_file)} '
                '(convert nuScenes first: python tools/create_data.py '
                'nuscenes --root ROOT --version v1.0-trainval --out '
                'DATA_ROOT)')
        super().__init__(data_root, info_file, **kwargs)
