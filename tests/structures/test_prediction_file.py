"""Predictions files: map JSON plus a NumPy features file, read without
pickling; malformed files are refused naming the file."""
import json

import numpy as np
import pytest

from projects.maprf.structures import (MapElements, MapJSONError,
                                       MapPrediction, dump_predictions,
                                       features_file, load_predictions)


def predictions():
    rng = np.random.default_rng(0)
    return [
        MapPrediction('scene/000', MapElements(
            [0, 2], rng.normal(size=(2, 20, 3)), [0.9, 0.4]),
            rng.normal(size=(2, 8)).astype(np.float32)),
        MapPrediction('scene/001', MapElements.empty(20, 3, True),
                      np.zeros((0, 8), np.float32)),
    ]


def test_round_trip_exact(tmp_path):
    path = str(tmp_path / 'preds.json')
    dump_predictions(path, predictions(), meta=dict(checkpoint='x.pth'))
    assert features_file(path) == str(tmp_path / 'preds.features.npz')
    loaded = load_predictions(path)
    assert list(loaded) == ['scene/000', 'scene/001']
    for want in predictions():
        got = loaded[want.token]
        np.testing.assert_array_equal(got.elements.points,
                                      want.elements.points)
        np.testing.assert_array_equal(got.elements.scores,
                                      want.elements.scores)
        np.testing.assert_array_equal(got.instance_features,
                                      want.instance_features)
    with open(path) as f:
        meta = json.load(f)['meta']
    assert meta['instance_features'] == dict(file='preds.features.npz',
                                             dims=8)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        'preds.features.npz', 'preds.json']  # no temporary files left


def test_without_features(tmp_path):
    path = str(tmp_path / 'preds.json')
    plain = [MapPrediction(p.token, p.elements) for p in predictions()]
    dump_predictions(path, plain)
    assert all(p.instance_features is None
               for p in load_predictions(path).values())
    with pytest.raises(ValueError, match='one width, or none'):
        dump_predictions(path, plain[:1] + predictions()[1:])


def test_refuses_pickles_and_mismatches(tmp_path):
    path = str(tmp_path / 'preds.json')
    dump_predictions(path, predictions())
    npz = features_file(path)
    objects = np.empty(2, dtype=object)
    np.savez(npz, tokens=np.array(['scene/000', 'scene/001']),
             counts=np.array([2, 0]), features=objects)
    with pytest.raises(MapJSONError, match='preds.features.npz.*pickled'):
        load_predictions(path)
    np.savez(npz, tokens=np.array(['scene/000', 'scene/001']),
             counts=np.array([1, 0]), features=np.zeros((1, 8)))
    with pytest.raises(MapJSONError, match="'scene/000': 2 elements but 1"):
        load_predictions(path)
    np.savez(npz, tokens=np.array(['scene/000']), counts=np.array([2]))
    with pytest.raises(MapJSONError, match='not a features file'):
        load_predictions(path)


def test_prediction_features_must_fit():
    with pytest.raises(ValueError, match='s/000.*instance_features'):
        MapPrediction('s/000', MapElements.empty(), np.zeros((2, 4)))
