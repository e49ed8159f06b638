"""Neighbours from timestamps; a split assembled from finished scenes."""
import json
import os.path as osp

import numpy as np

from projects.maprf.data_preparation.converters import (assemble_split,
                                                        neighbour_frames,
                                                        scene_done,
                                                        scene_folder,
                                                        write_scene_files)
from projects.maprf.structures import MapJSONSample, load_map_json


def test_neighbours_at_offsets():
    stamps = np.array([0.0, 0.5, 1.0, 2.1, 2.4, 4.0])
    rows = neighbour_frames(stamps, (-2.0, 2.0))
    assert rows[0] == {'-2.0': None, '2.0': 3}  # 2.1 nearest to 2.0
    assert rows[3] == {'-2.0': 0, '2.0': 5}
    # 2.4 - 2 = 0.4: 0.5 is nearer than 0.0; nothing 2 s after 4.0
    assert rows[4]['-2.0'] == 1 and rows[5]['2.0'] is None
    # a frame only a little later is not a neighbour (< a quarter offset)
    assert neighbour_frames(np.array([0.0, 0.4]), (2.0,))[0] == {'2.0': None}


def _scene(root, split, scene, n):
    frames = [dict(token=f'{scene}/{i:03d}', scene=scene) for i in range(n)]
    gt = [MapJSONSample(f['token'], [0], [np.zeros((2, 3))]) for f in frames]
    with scene_folder(root, split, scene) as folder:
        write_scene_files(root, split, scene, folder, frames, gt,
                          f'test {scene}', dict(location='here'))
    return frames


def test_assembled_split_keeps_scene_order(tmp_path):
    root = str(tmp_path)
    assert not scene_done(root, 'val', 'b')
    frames = _scene(root, 'val', 'b', 2) + _scene(root, 'val', 'a', 1)
    assert scene_done(root, 'val', 'a') and scene_done(root, 'val', 'b')
    with open(osp.join(root, 'val', 'b', 'frames.json')) as f:
        assert json.load(f) == dict(scene='b', frames=frames[:2],
                                    location='here')
    assemble_split(root, 'val', ['b', 'a'], dict(source='unit test'))
    with open(osp.join(root, 'infos', 'val.json')) as f:
        info = json.load(f)
    assert info == dict(meta=dict(source='unit test', split='val'),
                        frames=frames)
    gt = load_map_json(osp.join(root, 'gt', 'val.json'))
    assert list(gt.samples) == ['b/000', 'b/001', 'a/000']
    assert gt.meta['source'] == 'unit test GT, val'
