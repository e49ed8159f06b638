"""Every label generator labels inside the weak-supervision scope: one
that reads a data root's GT there is refused (naming the file and the
generator, with the scene), one that reads a label set is not, and the
scope holds only while a scene is labelled."""
import os

import numpy as np
import pytest
from label_set_fixtures import CountingGenerator, Frames

from projects.maprf.structures import (GTAccessError, MapJSONSample,
                                       dump_map_json, load_map_json)
from projects.maprf.utils import active_weak_supervision


class ReadingGenerator(CountingGenerator):
    """Reads ``path`` (a map JSON file) in every scene."""

    label_set = 'reading'

    def __init__(self, path):
        super().__init__()
        self.path = path
        self.scopes = []

    def label_scene(self, scene):
        self.scopes.append(active_weak_supervision())
        load_map_json(self.path)
        return super().label_scene(scene)


def _map_file(path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    dump_map_json(path, [MapJSONSample('scene0/000', np.array([0]), [
        np.array([[0.0, 0, 0], [5, 0, 0]])])], with_scores=False)
    return path


def test_a_generator_that_reads_the_gt_is_refused(tmp_path):
    frames = Frames(str(tmp_path), scenes=2)
    gt = _map_file(str(tmp_path / 'gt' / 'train.json'))
    with pytest.raises(GTAccessError, match='scene scene0') as info:
        ReadingGenerator(gt).label_dataset(frames, progress=False)
    assert gt in str(info.value) and 'reading' in str(info.value)
    assert active_weak_supervision() is None
    labels = _map_file(str(tmp_path / 'labels' / 'ipm.json'))
    generator = ReadingGenerator(labels)
    for _ in generator.label_scenes(frames, progress=False):
        assert active_weak_supervision() is None  # the caller's side
    assert generator.scopes == ['reading', 'reading']
    assert len(generator.label_dataset(frames, progress=False)) == 8
