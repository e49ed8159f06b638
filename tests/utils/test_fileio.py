"""read_json: values back, and errors that name the file."""
import gzip
import json

import pytest

from projects.maprf.utils import dump_json_atomic, read_json


def test_reads_plain_and_gzip_json(tmp_path):
    value = {'meta': {'split': 'val'}, 'frames': [1, 2.5, None, 'é']}
    dump_json_atomic(value, tmp_path / 'a.json')
    assert read_json(tmp_path / 'a.json') == value
    with gzip.open(tmp_path / 'a.json.gz', 'wt', encoding='utf-8') as f:
        json.dump(value, f)
    assert read_json(str(tmp_path / 'a.json.gz')) == value


def test_missing_file_names_it(tmp_path):
    path = tmp_path / 'none.json'
    with pytest.raises(FileNotFoundError, match='split file not found') as e:
        read_json(path, 'split file')
    assert str(path) in str(e.value)


@pytest.mark.parametrize('name, data', [
    ('truncated.json', b'{"frames": [1, 2'),
    ('empty.json', b''),
    ('latin1.json', '{"name": "caf\xe9"}'.encode('latin-1')),
    ('truncated.json.gz', gzip.compress(b'{"a": 1}')[:12]),
    ('plain.json.gz', b'{"a": 1}'),
])
def test_bad_files_name_the_file(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(ValueError, match='truncated or corrupt') as e:
        read_json(path, 'info file')
    assert str(path) in str(e.value) and 'info file' in str(e.value)
