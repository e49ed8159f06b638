"""InstanceMatches: validation, selection, JSON round trip."""
import numpy as np
import pytest

from projects.maprf.structures import (InstanceMatches, MapElements,
                                       MapPrediction)


def matches(kept=(2, 0), num_predictions=3):
    kept = list(kept)
    return InstanceMatches('s/000', num_predictions, kept, [5, 7][:len(kept)],
                           [1, 0][:len(kept)], [0, 1][:len(kept)],
                           [0.5, 0.25][:len(kept)], [0.4, 0.2][:len(kept)],
                           [0.1, 0.05][:len(kept)])


def prediction(n=3):
    return MapPrediction('s/000', MapElements(
        np.arange(n) % 3, np.arange(n * 2 * 3.0).reshape(n, 2, 3),
        np.linspace(0.9, 0.5, n)), np.arange(n * 4.0).reshape(n, 4))


def test_select_keeps_features_in_match_order():
    chosen = matches().select(prediction())
    assert chosen.elements.labels.tolist() == [2, 0]
    np.testing.assert_array_equal(chosen.instance_features[0],
                                  [8.0, 9.0, 10.0, 11.0])
    with pytest.raises(ValueError, match='s/000'):
        matches().select(prediction(4))


def test_json_round_trip():
    original = matches()
    back = InstanceMatches.from_json(original.to_json(), 'm.json')
    for name in ('kept', 'instances', 'targets', 'orders', 'costs'):
        np.testing.assert_array_equal(getattr(back, name),
                                      getattr(original, name))
    raw = original.to_json()
    del raw['costs']
    with pytest.raises(ValueError, match="m.json.*'s/000'.*costs"):
        InstanceMatches.from_json(raw, 'm.json')


def test_invalid_matches_are_refused():
    with pytest.raises(ValueError, match='distinct'):
        matches(kept=(1, 1))
    with pytest.raises(ValueError, match='within'):
        matches(kept=(3, ))
    with pytest.raises(ValueError, match='differ in length'):
        InstanceMatches('s/000', 3, [0], [1, 2], [0], [0], [0.0], [0.0],
                        [0.0])
    empty = InstanceMatches.empty('s/000', 4)
    assert len(empty) == 0 and empty.select(prediction(4)).elements.labels \
        .tolist() == []


def test_concatenate_keeps_part_order_and_refuses_mixed_frames():
    first, second = matches(kept=(2, )), matches(kept=(0, ))
    both = InstanceMatches.concatenate([first, second])
    assert both.kept.tolist() == [2, 0]
    assert both.instances.tolist() == [5, 5]
    with pytest.raises(ValueError, match='distinct'):
        InstanceMatches.concatenate([first, first])
    with pytest.raises(ValueError, match='different frames'):
        InstanceMatches.concatenate([first, matches(num_predictions=4)])
