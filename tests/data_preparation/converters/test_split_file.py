"""Split files: both forms, conflicts, and names that cannot be paths."""
import json

import pytest

from projects.maprf.data_preparation.converters import load_split_file


def _write(tmp_path, spec):
    path = tmp_path / 'split.json'
    path.write_text(json.dumps(spec) if not isinstance(spec, str) else spec)
    return str(path)


def test_both_forms(tmp_path):
    lists = _write(tmp_path, {'train_geo': ['a', 'b'], 'val_geo': ['c']})
    assert load_split_file(lists) == dict(a='train_geo', b='train_geo',
                                          c='val_geo')
    mapping = _write(tmp_path, {'scene-0061': 'val', 'scene-0001': 'train'})
    assert load_split_file(mapping, 'scene') == {'scene-0061': 'val',
                                                 'scene-0001': 'train'}


@pytest.mark.parametrize('spec, message', [
    ({'train': ['a'], 'val': ['a']}, 'log a is in the splits train and val'),
    ([1, 2], 'non-empty JSON object'),
    ({}, 'non-empty JSON object'),
    ({'train': ['a'], 'b': 'val'}, 'values must all be'),
    ('{"train": [', 'not valid JSON'),
])
def test_bad_files_name_the_file(tmp_path, spec, message):
    path = _write(tmp_path, spec)
    with pytest.raises(ValueError, match=message) as info:
        load_split_file(path)
    assert path in str(info.value)


@pytest.mark.parametrize('spec, bad', [
    ({'../../etc': ['scene-0061']}, '../../etc'),
    ({'a/b': ['scene-0061']}, 'a/b'),
    ({'scene-0061': '../../etc'}, '../../etc'),
    ({'train': ['../scene-0061']}, '../scene-0061'),
    ({'train': ['scene\x00']}, 'scene\x00'),
    ({'.git': ['scene-0061']}, '.git'),
])
def test_names_that_cannot_be_paths(tmp_path, spec, bad):
    path = _write(tmp_path, spec)
    with pytest.raises(ValueError, match='cannot be a file name') as info:
        load_split_file(path, 'scene')
    assert path in str(info.value) and repr(bad) in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match='split file not found'):
        load_split_file(str(tmp_path / 'none.json'))
