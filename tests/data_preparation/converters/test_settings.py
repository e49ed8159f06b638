"""Settings checks and the data root's meta.json."""
import json
from dataclasses import dataclass

import pytest

from projects.maprf.data_preparation.converters import (check_common_settings,
                                                        check_settings,
                                                        record_meta,
                                                        write_meta)


@dataclass
class _Settings:
    pc_range: tuple = (-30, -15, -5, 30, 15, 3)
    neighbour_offsets: tuple = (-2, 2)
    image_scale: float = 0.5
    label_scale: float = 1.0
    annotator_distance: float = 60.0


def test_common_settings():
    settings = _Settings()
    check_common_settings(settings)
    assert settings.pc_range == (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    assert settings.neighbour_offsets == (-2.0, 2.0)
    with pytest.raises(ValueError, match='pc_range'):
        check_common_settings(_Settings(pc_range=(0, 0, 0, 1, 1, 1, 1)))
    with pytest.raises(ValueError, match='pc_range'):
        check_common_settings(_Settings(pc_range=(1, -1, -1, 0, 1, 1)))
    with pytest.raises(ValueError, match='image_scale'):
        check_common_settings(_Settings(image_scale=1.5))
    with pytest.raises(ValueError, match='label_scale'):
        check_common_settings(_Settings(label_scale=0))
    check_common_settings(_Settings(label_scale=3.0))  # finer than the
    # cameras: a replay written as a sensor log, at its render size
    with pytest.raises(ValueError, match='annotator_distance'):
        check_common_settings(_Settings(annotator_distance=-1))


def test_meta_is_written_once_and_checked(tmp_path):
    root = str(tmp_path / 'root')
    meta = dict(generator='g', settings=dict(range=(1, 2)), source='x')
    check_settings(root, meta)  # nothing yet
    write_meta(root, meta)
    write_meta(root, dict(meta, generator='other'))  # kept as it was
    with open(tmp_path / 'root' / 'meta.json') as f:
        assert json.load(f)['generator'] == 'g'
    check_settings(root, dict(meta, source='ignored'))  # tuples as lists
    with pytest.raises(ValueError, match='other world settings'):
        check_settings(root, dict(meta, settings=dict(range=(1, 3))))
    (tmp_path / 'root' / 'meta.json').write_text('{"generator": ')
    with pytest.raises(ValueError, match='truncated.*Delete') as info:
        check_settings(root, meta)
    assert str(tmp_path / 'root' / 'meta.json') in str(info.value)


def test_measured_entries_are_recorded(tmp_path):
    root = str(tmp_path)
    write_meta(root, dict(generator='g', settings=dict(a=1)))
    record_meta(root, ego_height=0.33)
    with open(tmp_path / 'meta.json') as f:
        meta = json.load(f)
    assert meta == dict(generator='g', settings=dict(a=1), ego_height=0.33)
    check_settings(root, dict(generator='g', settings=dict(a=1)))
    with pytest.raises(ValueError, match=r"cannot change \['settings'\]"):
        record_meta(root, settings=dict(a=2))
