"""Predictions files: a model's :class:`MapPrediction` of many frames,
instance features included, in safe formats.

A predictions file is two files written side by side, each atomically:

- ``PRED.json``: map JSON with scores (what ``tools/eval_map.py`` reads);
  its ``meta.instance_features`` names the second file and the feature
  width;
- ``PRED.features.npz`` (beside it; :func:`features_file`): NumPy arrays
  only, read with ``allow_pickle=False``: ``tokens`` (T,) str, ``counts``
  (T,) int64 elements per token and ``features`` (sum counts, C) float32,
  the tokens' elements in JSON order.

Reading refuses anything else (a pickled array, missing keys, counts that
disagree with the JSON), naming the file.
"""
import os.path as osp
import zipfile
from typing import Dict, Iterable, Optional

import numpy as np

from ..utils import atomic_write
from .map_elements import MapElements
from .map_json import (MapJSONError, MapJSONSample, dump_map_json,
                       load_map_json)
from .map_prediction import MapPrediction

__all__ = ['features_file', 'dump_predictions', 'load_predictions']

_KEYS = ('tokens', 'counts', 'features')


def features_file(path: str) -> str:
    """The features file of a predictions file: ``PRED.json`` (or
    ``PRED.json.gz``) -> ``PRED.features.npz`` in the same folder."""
    stem = path
    for suffix in ('.gz', '.json'):
        stem = stem[:-len(suffix)] if stem.endswith(suffix) else stem
    return stem + '.features.npz'


def dump_predictions(path: str, predictions: Iterable[MapPrediction],
                     meta: Optional[dict] = None) -> None:
    """Writes predictions (map JSON) and, where they carry instance
    features, the features file, both atomically (features first, so a
    JSON that names features always has them).

    Args:
        path (str): the map JSON file.
        predictions (Iterable[MapPrediction]): the frames, in order; either
            all with ``instance_features`` of one width, or none.
        meta (dict, optional): extra ``meta`` keys (provenance).

    Raises:
        ValueError: some predictions have features and others not, or the
            widths differ.
    """
    predictions = list(predictions)
    with_features = [p.instance_features is not None for p in predictions]
    meta = dict(meta or {})
    if any(with_features):
        widths = {p.instance_features.shape[1] for p in predictions
                  if p.instance_features is not None}
        if not all(with_features) or len(widths) != 1:
            raise ValueError(f'{path}: every prediction needs instance '
                             'features of one width, or none has them '
                             f'(widths {sorted(widths)})')
        npz = features_file(path)
        with atomic_write(npz, 'wb') as f:
            np.savez(f, tokens=np.array([p.token for p in predictions],
                                        dtype=str),
                     counts=np.array([len(p.elements) for p in predictions],
                                     np.int64),
                     features=np.concatenate(
                         [p.instance_features for p in predictions]))
        meta['instance_features'] = dict(file=osp.basename(npz),
                                         dims=widths.pop())
    dump_map_json(path, (MapJSONSample.from_elements(p.token, p.elements)
                         for p in predictions), meta=meta)


def _read_features(npz: str, dims: int) -> tuple:
    """tokens, counts and features of a features file, checked."""
    try:
        with np.load(npz, allow_pickle=False) as data:
            missing = [k for k in _KEYS if k not in data.files]
            if missing:
                raise MapJSONError(f'{npz}: not a features file (no '
                                   f'{missing})')
            tokens, counts, features = (data[k] for k in _KEYS)
    except FileNotFoundError:
        raise FileNotFoundError(f'features file not found: {npz}') from None
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as e:
        raise MapJSONError(f'{npz}: not a NumPy features file without '
                           f'pickled objects ({e})') from None
    if (tokens.ndim != 1 or tokens.dtype.kind != 'U' or counts.shape !=
            tokens.shape or counts.dtype.kind != 'i' or features.ndim != 2
            or features.shape[1] != dims
            or len(features) != counts.sum()):
        raise MapJSONError(
            f'{npz}: tokens {tokens.shape} {tokens.dtype}, counts '
            f'{counts.shape} {counts.dtype} and features {features.shape} '
            f'do not fit together (features of width {dims} expected)')
    return tokens, counts, features


def load_predictions(path: str) -> Dict[str, MapPrediction]:
    """Reads a predictions file (see the module's description).

    Args:
        path (str): the map JSON file; its features file is read where
            its ``meta`` names one.

    Returns:
        dict: token -> MapPrediction (points as stored, scores, features
        or None), in file order.

    Raises:
        MapJSONError: a malformed file, elements with different point
            counts, or features that do not fit the JSON (naming the file
            and the token).
        FileNotFoundError: a file is missing.
    """
    loaded = load_map_json(path)
    spec = loaded.meta.get('instance_features')
    features = {}
    if spec is not None:
        if not isinstance(spec, dict) or not isinstance(
                spec.get('file'), str) or not isinstance(spec.get('dims'),
                                                          int):
            raise MapJSONError(f'{path}: meta.instance_features must be '
                               '{"file": name, "dims": int}')
        npz = osp.join(osp.dirname(osp.abspath(path)),
                       osp.basename(spec['file']))
        tokens, counts, flat = _read_features(npz, spec['dims'])
        starts = np.concatenate([[0], np.cumsum(counts)])
        features = {t: flat[s:e] for t, s, e in zip(tokens.tolist(),
                                                    starts[:-1], starts[1:])}
    out = {}
    for token, sample in loaded.samples.items():
        sizes = {len(p) for p in sample.polylines}
        if len(sizes) > 1:
            raise MapJSONError(f'{path}: sample {token!r}: predictions '
                               f'with different point counts {sorted(sizes)}')
        elements = (MapElements(sample.labels, np.stack(sample.polylines),
                                sample.scores) if len(sample) else
                    MapElements.empty(dims=loaded.dims, with_scores=True))
        frame_features = None
        if spec is not None:
            frame_features = features.get(token)
            count = 0 if frame_features is None else len(frame_features)
            if frame_features is None or count != len(elements):
                raise MapJSONError(
                    f'{path}: sample {token!r}: {len(elements)} elements but '
                    f'{count} instance features in its features file')
        out[token] = MapPrediction(token, elements, frame_features)
    return out
