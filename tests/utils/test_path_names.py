"""check_path_name: names that become paths."""
import pytest

from projects.maprf.utils import check_path_name
from projects.maprf.utils.path_names import MAX_NAME_LENGTH


@pytest.mark.parametrize('name', [
    'train', 'val_geo', 'scene-0061', '7fab2350-7eaf-3b7e-a39d-6937a4c1bede',
    'av2-log.v2', 'a' * MAX_NAME_LENGTH])
def test_safe_names_pass(name):
    assert check_path_name(name, 'split name') == name


@pytest.mark.parametrize('name', [
    '../../etc', 'a/b', 'a\\b', '..', '.', '.hidden', 'a..b', 'nul\x00',
    '', ' train', 'tab\t', 'é', 'a:b', '*', 'a' * (MAX_NAME_LENGTH + 1),
    None, 3])
def test_unsafe_names_are_refused_naming_where(name):
    with pytest.raises(ValueError, match='cannot be a file name') as e:
        check_path_name(name, 'splits.json: split name')
    assert str(e.value).startswith(f'splits.json: split name {name!r} ')
