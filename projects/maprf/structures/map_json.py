"""Map JSON, the exchange format of predictions, GT and label sets.

::

    {"meta": {"classes": ["divider", "ped_crossing", "boundary"],
              "frame": "ego", "dims": 3, "source": "..."},
     "samples": [{"token": "scene-0001/000012",
                  "elements": [{"label": "divider", "score": 0.93,
                                "instance": 4,
                                "points": [[x, y, z], ...]}]}]}

``score`` may be absent (1.0). ``instance`` (optional, an integer >= 0)
is the scene-wide 2D instance id the element labels, where its label
generator knows it (0: none); a later round's labeler reads it. All
points of a file have 2 or 3 coordinates. Loading validates everything
and names the file, token and element index of the first problem; writing
is atomic.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, Optional, Sequence

import numpy as np

from ..utils import dump_json_atomic, read_json
from .ground_truth import check_gt_access
from .map_elements import MAP_CLASSES, MapElements

__all__ = ['MapJSONError', 'MapJSONSample', 'MapJSON', 'load_map_json',
           'dump_map_json']


class MapJSONError(ValueError):
    """A map JSON file is malformed; the message says where."""


@dataclass
class MapJSONSample:
    """The map elements of one token as stored: vertices as given.

    Attributes:
        token (str): ``<scene>/<frame index>``.
        labels (ndarray): (N,) int64 class ids.
        polylines (list[ndarray]): N arrays (V_i, D), V_i >= 2, ego frame,
            metres.
        scores (ndarray): (N,) float64, 1.0 where the file gives none.
        instances (ndarray, optional): (N,) int64 2D instance ids, None
            where no element of the sample has one.
    """

    token: str
    labels: np.ndarray
    polylines: list
    scores: np.ndarray = field(default=None)
    instances: Optional[np.ndarray] = None

    def __post_init__(self):
        self.labels = np.asarray(self.labels, dtype=np.int64).reshape(-1)
        if self.scores is None:
            self.scores = np.ones(len(self.labels))
        self.scores = np.asarray(self.scores, dtype=np.float64).reshape(-1)
        if self.instances is not None:
            self.instances = np.array(self.instances,
                                      dtype=np.int64).reshape(-1)
            if len(self.instances) != len(self.labels):
                raise ValueError(f'{self.token}: {len(self.instances)} '
                                 f'instance ids for {len(self.labels)} '
                                 'elements')

    def __len__(self) -> int:
        return len(self.labels)

    @classmethod
    def from_elements(cls, token: str,
                      elements: MapElements) -> 'MapJSONSample':
        """The sample of ``elements`` (scores 1.0 if it has none)."""
        return cls(token, elements.labels.copy(), list(elements.points),
                   elements.scores, elements.instances)

    def to_elements(self, num_points: int, dims: int = 3) -> MapElements:
        """:class:`MapElements` resampled to ``num_points`` points each."""
        return MapElements.from_polylines(self.labels, self.polylines,
                                          num_points, self.scores, dims,
                                          self.instances)


@dataclass
class MapJSON:
    """A loaded map JSON file.

    Attributes:
        meta (dict): the file's ``meta`` (provenance and settings).
        samples (dict[str, MapJSONSample]): by token, in file order.
        classes (tuple[str]): class names; label ids index into them.
        dims (int): 2 or 3 coordinates per point (3 for a file without
            elements and without ``meta.dims``).
    """

    meta: dict
    samples: Dict[str, MapJSONSample]
    classes: tuple = MAP_CLASSES
    dims: int = 3


def _fail(path, where, message):
    raise MapJSONError(f'{path}: {where}: {message}')


def _parse_points(points, path, where):
    try:
        array = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        _fail(path, where, 'points must be a list of [x, y] or [x, y, z] '
              'numbers with the same length')
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        _fail(path, where, 'points must be a list of [x, y] or [x, y, z], '
              f'got an array of shape {array.shape}')
    if len(array) < 2:
        _fail(path, where, f'a polyline needs at least 2 points, got '
              f'{len(array)}')
    if not np.isfinite(array).all():
        _fail(path, where, 'points contain NaN or infinity')
    return array


def _parse_sample(raw, index, path, class_ids):
    where = f'sample {index}'
    if not isinstance(raw, dict):
        _fail(path, where, 'a sample must be an object')
    token = raw.get('token')
    if not isinstance(token, str) or not token:
        _fail(path, where, "missing key 'token' (a non-empty string)")
    where = f'sample {token!r}'
    elements = raw.get('elements')
    if not isinstance(elements, list):
        _fail(path, where, "missing key 'elements' (a list)")
    labels, polylines, scores, instances = [], [], [], []
    for e, element in enumerate(elements):
        at = f'{where}, element {e}'
        if not isinstance(element, dict):
            _fail(path, at, 'an element must be an object')
        for key in ('label', 'points'):
            if key not in element:
                _fail(path, at, f'missing key {key!r}')
        label = element['label']
        if label not in class_ids:
            _fail(path, at, f'unknown class {label!r}, expected one of '
                  f'{list(class_ids)}')
        score = element.get('score', 1.0)
        if isinstance(score, bool) or not isinstance(
                score, (int, float)) or not math.isfinite(score):
            _fail(path, at, f'score must be a finite number, got {score!r}')
        instance = element.get('instance', 0)
        if isinstance(instance, bool) or not isinstance(
                instance, int) or instance < 0:
            _fail(path, at, 'instance must be an integer >= 0, got '
                  f'{instance!r}')
        labels.append(class_ids[label])
        polylines.append(_parse_points(element['points'], path, at))
        scores.append(float(score))
        instances.append(instance)
    has_instances = any('instance' in e for e in elements)
    return MapJSONSample(token, np.array(labels, dtype=np.int64), polylines,
                         np.array(scores),
                         np.array(instances, np.int64) if has_instances
                         else None)


def load_map_json(path, classes: Sequence[str] = MAP_CLASSES) -> MapJSON:
    """Loads and validates a map JSON file.

    Args:
        path (str): the file (``.json``, or gzip-compressed ``.json.gz``).
        classes (Sequence[str]): the class names labels must come from; ids
            are indices into it.

    Returns:
        MapJSON: meta, samples by token (file order), classes and dims.

    Raises:
        MapJSONError: the file is not valid JSON or breaks the format (unknown
            class, NaN or infinity, fewer than 2 points, mixed dimensions,
            missing keys, duplicate tokens); the message names the file, the
            token and the element index.
        FileNotFoundError: there is no such file.
        GTAccessError: a GT file (see :func:`check_gt_access`) asked for
            inside the weak-supervision scope.
    """
    check_gt_access(path)
    try:
        raw = read_json(path, 'map JSON file')
    except ValueError as e:  # not JSON: truncated or corrupt
        raise MapJSONError(str(e)) from None
    if not isinstance(raw, dict) or not isinstance(raw.get('samples'), list):
        raise MapJSONError(f"{path}: missing key 'samples' (a list)")
    meta = raw.get('meta', {})
    if not isinstance(meta, dict):
        raise MapJSONError(f"{path}: 'meta' must be an object")
    check_gt_access(path, meta)
    class_ids = {name: i for i, name in enumerate(classes)}
    samples, first_index = {}, {}
    dims = meta.get('dims')
    if dims not in (None, 2, 3):
        raise MapJSONError(f'{path}: meta.dims must be 2 or 3, got {dims!r}')
    for index, raw_sample in enumerate(raw['samples']):
        sample = _parse_sample(raw_sample, index, path, class_ids)
        if sample.token in samples:
            raise MapJSONError(
                f'{path}: duplicate token {sample.token!r} (samples '
                f'{first_index[sample.token]} and {index})')
        for e, polyline in enumerate(sample.polylines):
            if dims is None:
                dims = polyline.shape[1]
            elif polyline.shape[1] != dims:
                raise MapJSONError(
                    f'{path}: sample {sample.token!r}, element {e}: '
                    f'{polyline.shape[1]}-D points in a file of {dims}-D '
                    'points (mixed dimensions)')
        samples[sample.token] = sample
        first_index[sample.token] = index
    return MapJSON(meta, samples, tuple(classes), dims or 3)


def dump_map_json(path,
                  samples: Iterable[MapJSONSample],
                  meta: Optional[dict] = None,
                  classes: Sequence[str] = MAP_CLASSES,
                  with_scores: bool = True) -> None:
    """Writes samples as a map JSON file, atomically.

    Args:
        path (str): the destination.
        samples (Iterable[MapJSONSample]): the samples, written in order.
        meta (dict, optional): extra ``meta`` keys (provenance such as
            ``source``, ``generator``, ``round``); ``classes``, ``frame`` and
            ``dims`` are filled in.
        classes (Sequence[str]): names of the label ids.
        with_scores (bool): write ``score`` (False for label sets and GT).
    """
    out, dims = [], set()
    for sample in samples:
        elements = []
        instances = (sample.instances if sample.instances is not None else
                     [None] * len(sample.labels))
        for label, polyline, score, instance in zip(
                sample.labels, sample.polylines, sample.scores, instances):
            polyline = np.asarray(polyline, dtype=np.float64)
            dims.add(polyline.shape[1])
            element = dict(label=classes[label], points=polyline.tolist())
            if with_scores:
                element['score'] = float(score)
            if instance is not None:
                element['instance'] = int(instance)
            elements.append(element)
        out.append(dict(token=sample.token, elements=elements))
    if len(dims) > 1:
        raise ValueError(f'{path}: samples mix dimensions {sorted(dims)}')
    full_meta = dict(classes=list(classes), frame='ego',
                     dims=dims.pop() if dims else 3)
    full_meta.update(meta or {})
    dump_json_atomic(
        dict(meta=full_meta, samples=out), path, allow_nan=False)
