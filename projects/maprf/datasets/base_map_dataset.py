"""BaseMapDataset: the sample contract, read from an info file.

Every MapRF dataset (synthetic, Argoverse 2, nuScenes, users' own) writes
the same info file, ``infos/<split>.json``::

    {"meta": {...}, "frames": [{"token": "<scene>/<frame>", "scene": ...,
       "frame_index": 12, "timestamp": 1.2, "ego2global": 4 x 4,
       "cams": [{"name", "image", "semantic", "instance", "width",
                 "height", "K": 3 x 3, "cam2ego": 4 x 4}],
       "neighbours": {"-2.0": "<scene>/<frame>" or null, "2.0": ...}}]}

(paths relative to the data root), and this class serves it as the sample
contract (see docs/data.md). The 3D GT map is never part of a sample: the
optional ``labels3d`` come from the label set the config names (weak or
pseudo labels, or the GT file only for the fully supervised upper bound).
"""
import json
import os.path as osp
from typing import Optional, Sequence

import numpy as np
from mmengine.dataset import BaseDataset
from mmengine.dist import barrier, get_rank, is_distributed
from mmengine.logging import print_log

from ..registry import LABEL_GENERATORS
from ..structures import MAP_CLASSES, MapElements, load_map_json
from ..utils import read_image
from .label_checks import check_labels2d

__all__ = ['BaseMapDataset']

_FRAME_KEYS = ('token', 'scene', 'frame_index', 'timestamp', 'ego2global',
               'cams', 'neighbours')
_CAM_KEYS = ('name', 'image', 'semantic', 'instance', 'K', 'cam2ego')


class BaseMapDataset(BaseDataset):
    """Frames of an info file, served as the sample contract.

    Each sample is a dict: ``token``, ``scene``, ``frame_index``,
    ``timestamp``, ``ego2global`` (4, 4); ``cams``: per camera ``name``,
    ``image`` ((H, W, 3) uint8 RGB, or its path with ``load_images=False``),
    ``K`` (3, 3) and ``cam2ego`` (4, 4); ``labels2d``: per camera
    ``semantic`` ((H, W) uint8 class id, 255 none) and ``instance`` ((H, W)
    int32, 0 none; both checked on load by :func:`.check_labels2d`);
    ``neighbours``: offset (seconds, str) -> token or None;
    and, with a label set, ``labels3d`` (MapElements, ego frame; empty for
    frames the set has no entry for).

    Args:
        data_root (str): the dataset folder.
        info_file (str): the info file, relative to ``data_root``.
        label_file (str, optional): a label set (map JSON) for
            ``labels3d``.
        label_generator (dict, optional): a ``LABEL_GENERATORS`` config
            (e.g. ``dict(type='IPMLabeler')``) that makes ``label_file``
            from this split's 2D labels if the file does not exist yet
            (rank 0 of a distributed run; the others wait). Resumable.
        num_points (int): points per element of ``labels3d``.
        load_images (bool): load the images (False: their paths).
        load_labels2d (bool): load the 2D labels (False: their paths).
        labels2d_dir (str, optional): a folder of 2D labels read instead
            of the info file's (users' own): per frame and camera
            ``<labels2d_dir>/<token>/<camera>_semantic.png`` and
            ``..._instance.png`` (docs/data.md); every file must exist.
        pipeline (Sequence): transforms applied to each sample.
        test_mode (bool): mmengine's test mode.
    """

    METAINFO = dict(classes=MAP_CLASSES)

    def __init__(self,
                 data_root: str,
                 info_file: str,
                 label_file: Optional[str] = None,
                 label_generator: Optional[dict] = None,
                 num_points: int = 20,
                 load_images: bool = True,
                 load_labels2d: bool = True,
                 labels2d_dir: Optional[str] = None,
                 pipeline: Sequence = (),
                 test_mode: bool = False):
        self.labels2d_dir = labels2d_dir
        self.num_points = num_points
        self.load_images = load_images
        self.load_labels2d = load_labels2d
        self.label_file = None
        self._labels = {}
        super().__init__(
            ann_file=info_file,
            data_root=data_root,
            pipeline=list(pipeline),
            test_mode=test_mode,
            serialize_data=False)
        if label_generator is not None:
            self._make_label_set(label_file, label_generator)
        self.set_label_file(label_file)
        self._index = {info['token']: i for i, info in
                       enumerate(self.data_list)}

    def load_data_list(self) -> list:
        """Reads and checks the info file; paths become absolute."""
        try:
            with open(self.ann_file, encoding='utf-8') as f:
                frames = json.load(f)['frames']
        except FileNotFoundError:
            raise FileNotFoundError(
                f'info file not found: {self.ann_file}') from None
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise ValueError(f'{self.ann_file}: not a MapRF info file '
                             f'({e!r}); truncated or corrupt?') from None
        for i, frame in enumerate(frames):
            missing = [k for k in _FRAME_KEYS if k not in frame]
            if missing:
                raise ValueError(
                    f'{self.ann_file}: frame {i} '
                    f'({frame.get("token", "no token")}) lacks {missing}')
            for cam in frame['cams']:
                missing = [k for k in _CAM_KEYS if k not in cam]
                if missing:
                    raise ValueError(
                        f'{self.ann_file}: frame {frame["token"]}, camera '
                        f'{cam.get("name", "?")} lacks {missing}')
                for key in ('image', 'semantic', 'instance'):
                    cam[key] = osp.join(self.data_root, cam[key])
        if self.labels2d_dir is not None:
            _use_labels2d_dir(frames, self.labels2d_dir)
        return frames

    def _make_label_set(self, label_file, label_generator):
        if label_file is None:
            raise ValueError('label_generator needs a label_file to write')
        # rank 0 decides and makes it; every rank waits for it
        if get_rank() == 0 and not osp.exists(label_file):
            # label generators import datasets: import on use
            from ..label_generators import write_label_set
            print_log(f'Making the label set {label_file} with '
                      f'{label_generator} (first use)', logger='current')
            frames = BaseMapDataset(self.data_root,
                                    osp.abspath(self.ann_file),
                                    load_images=False,
                                    labels2d_dir=self.labels2d_dir)
            split = osp.splitext(osp.basename(self.ann_file))[0]
            write_label_set(LABEL_GENERATORS.build(label_generator),
                            frames, label_file, split)
        if is_distributed():
            barrier()

    def set_label_file(self, label_file: Optional[str]) -> None:
        """Serves ``labels3d`` from this label set from now on (None: no
        ``labels3d``).

        Args:
            label_file (str, optional): a map JSON label set.
        """
        self._labels = {} if label_file is None else load_map_json(
            label_file).samples
        self.label_file = label_file

    def index_of(self, token: str) -> int:
        """The index of the frame with this token."""
        return self._index[token]

    def load_sample(self, info: dict) -> dict:
        """The sample contract of one frame (arrays loaded).

        Args:
            info (dict): a frame of the info file.
        """
        sample = dict(info)
        sample['ego2global'] = np.asarray(info['ego2global'], np.float64)
        cams, labels2d = [], []
        for cam in info['cams']:
            cams.append(
                dict(name=cam['name'],
                     image=_read(cam['image'], info, cam)
                     if self.load_images else cam['image'],
                     K=np.asarray(cam['K'], np.float64),
                     cam2ego=np.asarray(cam['cam2ego'], np.float64)))
            if self.load_labels2d:
                labels2d.append(self._labels2d(info, cam, cams[-1]['image']))
            else:
                labels2d.append(dict(semantic=cam['semantic'],
                                     instance=cam['instance']))
        sample['cams'], sample['labels2d'] = cams, labels2d
        if self.label_file is not None:
            labels = self._labels.get(info['token'])
            sample['labels3d'] = (MapElements.empty(self.num_points)
                                  if labels is None else
                                  labels.to_elements(self.num_points))
        return sample

    def _labels2d(self, info, cam, image):
        semantic = _read(cam['semantic'], info, cam, color=False)
        instance = _read(cam['instance'], info, cam, color=False)
        if isinstance(image, np.ndarray):
            size = image.shape[1], image.shape[0]
        elif 'width' in cam and 'height' in cam:
            size = cam['width'], cam['height']
        else:
            size = None
        check_labels2d(
            semantic, instance, len(self.metainfo['classes']),
            f'{info["token"]} {cam["name"]} ({cam["semantic"]}, '
            f'{cam["instance"]})', size)
        return dict(semantic=semantic, instance=instance.astype(np.int32))

    def prepare_data(self, idx: int):
        return self.pipeline(self.load_sample(self.get_data_info(idx)))


def _read(path, info, cam, color=True):
    """An image or label file of a frame's camera; errors name both."""
    try:
        return read_image(path, color)
    except (FileNotFoundError, ValueError) as e:
        raise type(e)(f'frame {info["token"]}, camera {cam["name"]}: {e}') \
            from None


def _use_labels2d_dir(frames, folder):
    """Points every camera's 2D labels into ``folder``; all must exist."""
    missing = []
    for frame in frames:
        for cam in frame['cams']:
            stem = osp.join(folder, frame['token'], cam['name'])
            cam['semantic'] = f'{stem}_semantic.png'
            cam['instance'] = f'{stem}_instance.png'
            missing += [p for p in (cam['semantic'], cam['instance'])
                        if not osp.isfile(p)]
    if missing:
        raise FileNotFoundError(
            f'{len(missing)} 2D label files missing in {folder}, e.g. '
            f'{missing[:3]} (expected <token>/<camera>_semantic.png and '
            '_instance.png per frame and camera)')
