import json
import os

import numpy as np
import pytest

from projects.maprf.structures import (MapElements, MapJSONError,
                                       MapJSONSample, dump_map_json,
                                       load_map_json)


def write(tmp_path, obj, name='map.json'):
    path = tmp_path / name
    path.write_text(json.dumps(obj))
    return str(path)


def element(label='divider', points=((0, 0, 0), (1, 0, 0)), **kw):
    return dict(label=label, points=[list(p) for p in points], **kw)


def test_round_trip(tmp_path):
    samples = [
        MapJSONSample('s/000', [0, 2], [np.zeros((2, 3)),
                                        np.ones((5, 3))], [0.3, 0.7]),
        MapJSONSample.from_elements('s/001', MapElements.empty()),
    ]
    path = str(tmp_path / 'out' / 'pred.json')
    dump_map_json(path, samples, meta=dict(source='test', round=1))
    loaded = load_map_json(path)
    assert list(loaded.samples) == ['s/000', 's/001']
    assert loaded.meta['source'] == 'test' and loaded.meta['dims'] == 3
    assert loaded.dims == 3
    s = loaded.samples['s/000']
    assert s.labels.tolist() == [0, 2] and s.scores.tolist() == [0.3, 0.7]
    np.testing.assert_array_equal(s.polylines[1], np.ones((5, 3)))
    assert os.listdir(tmp_path / 'out') == ['pred.json']  # no temp left


def test_instance_ids_round_trip_where_a_generator_gives_them(tmp_path):
    with_ids = MapElements([0, 2], np.zeros((2, 4, 3)), instances=[7, 0])
    path = str(tmp_path / 'labels.json')
    dump_map_json(path, [MapJSONSample.from_elements('s/0', with_ids),
                         MapJSONSample.from_elements('s/1', with_ids[:0]),
                         MapJSONSample.from_elements(
                             's/2', MapElements([1], np.zeros((1, 4, 3))))],
                  with_scores=False)
    raw = json.load(open(path))['samples']
    assert [e['instance'] for e in raw[0]['elements']] == [7, 0]
    assert 'instance' not in raw[2]['elements'][0]
    loaded = load_map_json(path).samples
    back = loaded['s/0'].to_elements(4)
    assert back.instances.tolist() == [7, 0]
    assert back[back.labels == 2].instances.tolist() == [0]
    assert loaded['s/2'].instances is None
    assert loaded['s/2'].to_elements(4).instances is None
    # an element without one in a sample whose others have one: 0 (none)
    mixed = write(tmp_path, dict(samples=[dict(token='a/0', elements=[
        element(instance=3), element()])]))
    assert load_map_json(mixed).samples['a/0'].instances.tolist() == [3, 0]


def test_score_defaults_to_one_and_gzip(tmp_path):
    import gzip
    path = str(tmp_path / 'gt.json.gz')
    with gzip.open(path, 'wt') as f:
        json.dump(dict(samples=[dict(token='a/0', elements=[element()])]), f)
    assert load_map_json(path).samples['a/0'].scores.tolist() == [1.0]


@pytest.mark.parametrize('samples, message', [
    ([dict(token='a/0', elements=[element(label='lane')])],
     "sample 'a/0', element 0: unknown class 'lane'"),
    ([dict(token='a/0', elements=[element(), element(
        points=[(0, 0, float('nan')), (1, 0, 0)])])],
     "sample 'a/0', element 1: points contain NaN"),
    ([dict(token='a/0', elements=[element(points=[(0, 0, 0)])])],
     "sample 'a/0', element 0: a polyline needs at least 2 points"),
    ([dict(token='a/0', elements=[element(), element(
        points=[(0, 0), (1, 0)])])],
     "sample 'a/0', element 1: 2-D points in a file of 3-D points"),
    ([dict(token='a/0', elements=[element(points=[(0, 0), (1, 0, 0)])])],
     "sample 'a/0', element 0: points must be"),
    ([dict(token='a/0', elements=[dict(label='divider')])],
     "sample 'a/0', element 0: missing key 'points'"),
    ([dict(elements=[])], "sample 0: missing key 'token'"),
    ([dict(token='a/0')], "sample 'a/0': missing key 'elements'"),
    ([dict(token='a/0', elements=[]), dict(token='a/0', elements=[])],
     "duplicate token 'a/0' (samples 0 and 1)"),
    ([dict(token='a/0', elements=[element(score='high')])],
     "sample 'a/0', element 0: score must be a finite number"),
    ([dict(token='a/0', elements=[element(), element(instance=-1)])],
     "sample 'a/0', element 1: instance must be an integer >= 0"),
    ([dict(token='a/0', elements=[element(instance=2.5)])],
     "sample 'a/0', element 0: instance must be an integer >= 0"),
    ([dict(token='a/0', elements=[element(instance=True)])],
     "sample 'a/0', element 0: instance must be an integer >= 0"),
])
def test_malformed_files_name_the_problem(tmp_path, samples, message):
    path = write(tmp_path, dict(samples=samples))
    with pytest.raises(MapJSONError) as info:
        load_map_json(path)
    assert path in str(info.value)
    assert message in str(info.value)


def test_not_json_or_no_samples(tmp_path):
    bad = tmp_path / 'bad.json'
    bad.write_text('{"samples": [')
    with pytest.raises(MapJSONError, match='not valid JSON'):
        load_map_json(str(bad))
    with pytest.raises(MapJSONError, match="missing key 'samples'"):
        load_map_json(write(tmp_path, dict(meta={})))


def test_failed_dump_keeps_the_old_file(tmp_path):
    path = str(tmp_path / 'labels.json')
    dump_map_json(path, [MapJSONSample('a/0', [0], [np.zeros((2, 3))])])
    before = open(path).read()
    broken = MapJSONSample('a/1', [0], [np.full((2, 3), np.nan)])
    with pytest.raises(ValueError):
        dump_map_json(path, [broken])
    assert open(path).read() == before
    assert os.listdir(tmp_path) == ['labels.json']
