"""BaseMapDataset: the sample contract, read from an info file.

Every MapRF dataset (synthetic, Argoverse 2, nuScenes, users' own) writes
the same info file, ``infos/<split>.json``::

    {"meta": {...}, "frames": [{"token": "<scene>/<frame>", "scene": ...,
       "frame_index": 12, "timestamp": 1.2, "ego2global": 4 x 4,
       "cams": [{"name", "image", "semantic", "instance", "width",
                 "height", "K": 3 x 3, "cam2ego": 4 x 4, "label_width",
                 "label_height", "label_K": 3 x 3}],
       "neighbours": {"-2.0": "<scene>/<frame>" or null, "2.0": ...}}]}

(paths relative to the data root), and this class serves it as the sample
contract (see docs/data.md). The 3D GT map is never part of a sample: the
optional ``labels3d`` come from the label set the config names (weak or
pseudo labels, or the GT file only for the fully supervised upper bound).
A dataset only reads label sets; generators make them
(``projects.maprf.label_generators``).
"""
import os.path as osp
from typing import Optional, Sequence

import numpy as np
from mmengine.dataset import BaseDataset

from ..structures import (MAP_CLASSES, MapElements, data_identity,
                          labels2d_file_names, load_map_json,
                          provenance_mismatches, weak_label_problem)
from ..utils import read_image, read_json, weak_supervision
from .info_schema import check_frame, label_geometry
from .label_checks import check_labels2d
from .labels2d_noise import Labels2DNoise

__all__ = ['BaseMapDataset']


class BaseMapDataset(BaseDataset):
    """Frames of an info file, served as the sample contract.

    Each sample is a dict: ``token``, ``scene``, ``frame_index``,
    ``timestamp``, ``ego2global`` (4, 4); ``cams``: per camera ``name``,
    ``image`` ((H, W, 3) uint8 RGB, or its path with ``load_images=False``),
    ``K`` (3, 3) of the image, ``cam2ego`` (4, 4), ``label_K`` (3, 3) and
    ``label_size`` ((W', H') pixels, or None where neither the info file
    nor a loaded image gives it) of its 2D labels (the image's where the
    info file has no label keys); ``labels2d``: per camera ``semantic``
    ((H', W') uint8 class id, 255 none) and ``instance`` ((H', W') int32,
    0 none; both checked on load by :func:`.check_labels2d`, then made
    noisy with ``labels2d_noise``);
    ``neighbours``: offset (seconds, str) -> token or None;
    and, with a label set, ``labels3d`` (MapElements, ego frame; empty for
    frames the set has no entry for).

    Args:
        data_root (str): the dataset folder.
        info_file (str): the info file, relative to ``data_root``.
        label_file (str, optional): a label set (map JSON) for
            ``labels3d``; checked by :meth:`set_label_file`.
        label_expect (dict, optional): provenance the label set must
            record (e.g. ``dict(label_set='ipm', generator=dict(
            mode='elevation'))``; see :meth:`set_label_file`).
        min_label_coverage (float): the least share of the split's frames
            the label set must have an entry for.
        supervised (bool): the label set may be one a weak labeller did
            not make: the 3D GT (the fully supervised upper bound) or a
            hand-made set. False (default, weak supervision): such a set,
            or one made from the GT (an oracle set), is refused
            (:func:`weak_label_problem`).
        num_points (int): points per element of ``labels3d``.
        load_images (bool): load the images (False: their paths).
        load_labels2d (bool): load the 2D labels (False: their paths).
        labels2d_dir (str, optional): a folder of 2D labels read instead
            of the info file's (users' own): per frame and camera
            ``<labels2d_dir>/<token>/<camera>_semantic.png`` and
            ``..._instance.png`` (docs/data.md); every file must exist.
        labels2d_noise (dict, optional): :class:`.Labels2DNoise` settings
            (``jitter``, ``drop``, ``flip``, ``split``, ``seed``), applied
            to the 2D labels on load, the same for a seed, frame and
            camera in every process; None: clean labels.
        pipeline (Sequence): transforms applied to each sample.
        test_mode (bool): mmengine's test mode.
    """

    METAINFO = dict(classes=MAP_CLASSES)

    def __init__(self,
                 data_root: str,
                 info_file: str,
                 label_file: Optional[str] = None,
                 label_expect: Optional[dict] = None,
                 min_label_coverage: float = 0.9,
                 supervised: bool = False,
                 num_points: int = 20,
                 load_images: bool = True,
                 load_labels2d: bool = True,
                 labels2d_dir: Optional[str] = None,
                 labels2d_noise: Optional[dict] = None,
                 pipeline: Sequence = (),
                 test_mode: bool = False):
        self.labels2d_dir = labels2d_dir
        #: the noise made on loading 2D labels (falsy: none)
        self.labels2d_noise = Labels2DNoise.from_dict(labels2d_noise)
        self.num_points = num_points
        self.load_images = load_images
        self.load_labels2d = load_labels2d
        self.min_label_coverage = min_label_coverage
        self.supervised = supervised
        self.label_file = None
        self._labels = {}
        #: the split's name (the info file's stem, e.g. 'train')
        self.split = osp.splitext(osp.basename(info_file))[0]
        super().__init__(
            ann_file=info_file,
            data_root=data_root,
            pipeline=list(pipeline),
            test_mode=test_mode,
            serialize_data=False)
        meta_file = osp.join(self.data_root, 'meta.json')
        #: the data root's own description (``meta.json``; {} if none)
        self.data_meta = (read_json(meta_file, 'data root description')
                          if osp.isfile(meta_file) else {})
        self._index = {info['token']: i for i, info in
                       enumerate(self.data_list)}
        self.set_label_file(label_file, label_expect)

    def load_data_list(self) -> list:
        """Reads and checks the info file; paths become absolute."""
        info = read_json(self.ann_file, 'info file')
        if not isinstance(info, dict) or not isinstance(info.get('frames'),
                                                        list):
            raise ValueError(f'{self.ann_file}: not a MapRF info file (no '
                             'list of frames); truncated or corrupt?')
        frames = info['frames']
        for frame in frames:
            check_frame(frame, self.ann_file)
            for cam in frame['cams']:
                for key in ('image', 'semantic', 'instance'):
                    cam[key] = osp.join(self.data_root, cam[key])
        if self.labels2d_dir is not None:
            _use_labels2d_dir(frames, self.labels2d_dir)
        return frames

    def set_label_file(self, label_file: Optional[str],
                       expect: Optional[dict] = None) -> None:
        """Serves ``labels3d`` from this label set from now on (None: no
        ``labels3d``).

        The set must fit this dataset: where its ``meta`` records a
        ``split`` it must be this split's, where it records the data
        root's identity (``source``) it must be this data root's (a moved
        root keeps its identity; without one, the recorded ``data_root``
        path must be this one), every entry of ``expect`` must be recorded
        alike, and it must have entries for at least
        ``min_label_coverage`` of the split's frames; unless the dataset is
        ``supervised``, a weak labeller must have made it.

        Args:
            label_file (str, optional): a map JSON label set.
            expect (dict, optional): provenance it must record (dicts
                compare key by key).

        Raises:
            ValueError: the set does not fit, naming the file and each
                difference (or the split and the counts).
        """
        if label_file is None:
            self._labels, self.label_file = {}, None
            return
        if self.supervised:
            labels = load_map_json(label_file)
        else:
            with weak_supervision(f'the weakly supervised dataset '
                                  f'({self.data_root}, split {self.split})'):
                labels = load_map_json(label_file)
        problems = provenance_mismatches(labels.meta, self._expected(
            labels.meta, expect))
        if problems:
            raise ValueError(
                f'{label_file}: this label set was not made for this '
                f'dataset ({self.data_root}, split {self.split}): '
                + '; '.join(problems) + '. Make it again (e.g. delete it '
                'and rerun) or point label_file elsewhere')
        weak = weak_label_problem(labels.meta)
        if weak and not self.supervised:
            raise ValueError(
                f'{label_file}: a weakly supervised dataset ({self.data_root}'
                f', split {self.split}) does not train on this label set: '
                f'{weak}. The fully supervised upper bound sets '
                'supervised=True (configs/mapqr/*_gt.py)')
        covered = sum(info['token'] in labels.samples
                      for info in self.data_list)
        if covered < self.min_label_coverage * len(self.data_list):
            raise ValueError(
                f'{label_file}: labels for {covered} of the '
                f'{len(self.data_list)} frames of split {self.split!r} '
                f'({self.ann_file}), fewer than min_label_coverage='
                f'{self.min_label_coverage}; the rest would train as '
                'background')
        self._labels, self.label_file = labels.samples, label_file

    def _expected(self, recorded: dict, expect: Optional[dict]) -> dict:
        """What a label set's meta must record to fit this dataset."""
        want = dict(expect or {})
        if 'split' in recorded:
            want.setdefault('split', self.split)
        identity = data_identity(self.data_meta)
        if isinstance(recorded.get('source'), dict) and identity:
            # compare what the set recorded of the data root's identity
            want.setdefault('source', {k: identity.get(k)
                                       for k in recorded['source']})
        elif 'data_root' in recorded:
            want.setdefault('data_root', osp.abspath(self.data_root))
        return want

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
        for k, cam in enumerate(info['cams']):
            image = (_read(cam['image'], info, cam) if self.load_images
                     else cam['image'])
            label_K, label_size = label_geometry(cam)
            if label_size is None and isinstance(image, np.ndarray):
                label_size = image.shape[1], image.shape[0]
            cams.append(
                dict(name=cam['name'], image=image,
                     K=np.asarray(cam['K'], np.float64),
                     cam2ego=np.asarray(cam['cam2ego'], np.float64),
                     label_K=label_K, label_size=label_size))
            if self.load_labels2d:
                labels2d.append(self._labels2d(
                    info, cam, label_size,
                    info['frame_index'] * len(info['cams']) + k, k))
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

    def _labels2d(self, info, cam, size, slot, index):
        """A camera's 2D labels, checked against the labels' size, then
        made noisy (``slot``: the camera's index in the scene)."""
        semantic = _read(cam['semantic'], info, cam, color=False)
        instance = _read(cam['instance'], info, cam, color=False)
        num_classes = len(self.metainfo['classes'])
        check_labels2d(
            semantic, instance, num_classes,
            f'{info["token"]} {cam["name"]} ({cam["semantic"]}, '
            f'{cam["instance"]})', size)
        instance = instance.astype(np.int32)
        if self.labels2d_noise:
            semantic, instance = self.labels2d_noise.apply(
                semantic, instance, num_classes, info['token'], index, slot)
        return dict(semantic=semantic, instance=instance)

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
            cam['semantic'], cam['instance'] = labels2d_file_names(
                folder, frame['token'], cam['name'])
            missing += [p for p in (cam['semantic'], cam['instance'])
                        if not osp.isfile(p)]
    if missing:
        raise FileNotFoundError(
            f'{len(missing)} 2D label files missing in {folder}, e.g. '
            f'{missing[:3]} (expected <token>/<camera>_semantic.png and '
            '_instance.png per frame and camera)')
