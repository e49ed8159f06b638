"""The scene folder is swapped in whole, or not at all."""
import os

import pytest

from projects.maprf.data_preparation.converters import scene_folder


def test_finished_scene_replaces_the_old_one(tmp_path):
    with scene_folder(str(tmp_path), 'train', 'scene-1') as folder:
        assert folder == str(tmp_path / 'train' / '.scene-1.partial')
        (tmp_path / 'train' / '.scene-1.partial' / 'a.txt').write_text('1')
    assert os.listdir(tmp_path / 'train') == ['scene-1']
    with scene_folder(str(tmp_path), 'train', 'scene-1') as folder:
        assert os.listdir(folder) == []  # fresh
        (tmp_path / 'train' / '.scene-1.partial' / 'b.txt').write_text('2')
    assert os.listdir(tmp_path / 'train') == ['scene-1']
    assert os.listdir(tmp_path / 'train' / 'scene-1') == ['b.txt']


@pytest.mark.parametrize('error', [ValueError, KeyboardInterrupt])
def test_failed_scene_leaves_the_old_one(tmp_path, error):
    with scene_folder(str(tmp_path), 'val', 's') as folder:
        (tmp_path / 'val' / '.s.partial' / 'old.txt').write_text('old')
    with pytest.raises(error):
        with scene_folder(str(tmp_path), 'val', 's') as folder:
            (tmp_path / 'val' / '.s.partial' / 'new.txt').write_text('new')
            raise error
    assert not os.path.exists(folder)
    assert os.listdir(tmp_path / 'val') == ['s']
    assert os.listdir(tmp_path / 'val' / 's') == ['old.txt']


def test_leftovers_of_a_crash_are_removed(tmp_path):
    for leftover in ('.s.partial', '.s.old'):
        os.makedirs(tmp_path / 'train' / leftover / 'stale')
    with scene_folder(str(tmp_path), 'train', 's') as folder:
        assert os.listdir(folder) == []
    assert os.listdir(tmp_path / 'train') == ['s']
