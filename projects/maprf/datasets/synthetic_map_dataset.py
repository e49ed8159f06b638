"""SyntheticMapDataset: a split of the embedded synthetic world, read from
its data root (made by ``tools/create_data.py synthetic``, or on first use
by ``tools/train.py``: :func:`prepare_data_roots`)."""
import os.path as osp
from typing import Dict, Optional

from ..registry import DATASETS
from ..structures import provenance_mismatches
from ..utils import read_json
from .base_map_dataset import BaseMapDataset

__all__ = ['SyntheticMapDataset']


def _stated(world: dict) -> dict:
    """The world settings a config states, as the data root records them
    (road features only where switched off; tuples as lists)."""
    stated = dict(world)
    features = {k: False for k, on in stated.pop('features', {}).items()
                if not on}
    if features:
        stated['features'] = features
    return stated


@DATASETS.register_module()
class SyntheticMapDataset(BaseMapDataset):
    """A split of the synthetic world (sample contract of
    :class:`BaseMapDataset`).

    The data root must exist (this class reads; it generates nothing):
    ``tools/train.py`` makes a config's world on first use
    (:func:`projects.maprf.data_preparation.prepare_data_roots`), as does
    ``tools/create_data.py synthetic``. Every world setting given, the
    scenes and the seed must be what the root records it was made with.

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

    #: the default data root and scenes per split
    DATA_ROOT = 'data/synthetic'
    SCENES = dict(train=40, val=8)

    def __init__(self,
                 data_root: str = DATA_ROOT,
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
        scenes = dict(scenes or self.SCENES)
        if split not in scenes:
            raise ValueError(f'split {split!r} is not among the scenes '
                             f'{scenes}')
        info_file = osp.join('infos', f'{split}.json')
        if not osp.exists(osp.join(data_root, info_file)):
            raise FileNotFoundError(
                f'{osp.join(data_root, info_file)}: the synthetic world is '
                'not made there yet; make it with python tools/create_data.py'
                f' synthetic --out {data_root} (tools/train.py makes a '
                "config's world on first use)")
        meta_file = osp.join(data_root, 'meta.json')
        if osp.isfile(meta_file):
            asked = dict(settings=_stated(world or {}), scenes=scenes,
                         seed=seed)
            problems = provenance_mismatches(
                read_json(meta_file, 'data root description'), asked)
            if problems:
                raise ValueError(
                    f'{meta_file}: the data root was made with other world '
                    f'settings than asked: {"; ".join(problems)}; delete '
                    'the folder or point data_root elsewhere')
        super().__init__(data_root, info_file, label_file, label_expect,
                         min_label_coverage, supervised, num_points,
                         load_images, load_labels2d, labels2d_dir,
                         labels2d_noise, pipeline, test_mode)
