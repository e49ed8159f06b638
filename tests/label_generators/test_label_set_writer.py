"""LabelSetWriter and write_label_set: atomic, resumable, provenance,
injective scene files, recovery from a crash while opening, and ranks
that share the scenes."""
import json
import os
import os.path as osp
import threading

import numpy as np
import pytest
from label_set_fixtures import CountingGenerator, Frames

from projects.maprf.label_generators import (LabelSetWriter,
                                             label_set_provenance,
                                             write_label_set)
from projects.maprf.structures import MapElements, load_map_json


def _elements(y):
    return MapElements([0], np.array([[[0.0, y, 0.0], [5.0, y, 0.0]]]))


def test_scenes_are_kept_until_finish(tmp_path):
    out = str(tmp_path / 'labels.json')
    writer = LabelSetWriter(out, dict(label_set='x', round=1))
    writer.add('b', {'b/000': _elements(1.0)})
    assert not osp.exists(out)
    again = LabelSetWriter(out, dict(label_set='x', round=1))  # a restart
    assert again.done == {'b'}
    again.add('a', {'a/000': _elements(2.0), 'a/001': _elements(3.0)})
    stats = again.finish(['a/000', 'a/001', 'b/000', 'c/000'], seconds=1.5)
    assert stats == dict(frames=3, elements=3)
    labels = load_map_json(out)
    assert list(labels.samples) == ['a/000', 'a/001', 'b/000']
    assert labels.meta['label_set'] == 'x' and labels.meta['round'] == 1
    assert labels.meta['seconds'] == 1.5 and labels.meta['frames'] == 3
    assert not osp.exists(out + '.partial')


def test_a_run_with_other_provenance_is_refused(tmp_path):
    out = str(tmp_path / 'labels.json')
    LabelSetWriter(out, dict(label_set='x', round=1)).add(
        'a', {'a/000': _elements(0.0)})
    with pytest.raises(ValueError, match=r"differ in \['round'\]") as info:
        LabelSetWriter(out, dict(label_set='x', round=2))
    assert out + '.partial' in str(info.value)


def test_scene_files_are_named_injectively(tmp_path):
    out = str(tmp_path / 'labels.json')
    writer = LabelSetWriter(out, {})
    scenes = ['a/b', 'a_b', 'a%2Fb', '..', 'a b', 'ü']
    for i, scene in enumerate(scenes):
        writer.add(scene, {f'{scene}/000': _elements(float(i))})
    files = [f for f in os.listdir(out + '.partial')
             if f.endswith('.scene.json')]
    assert len(files) == len(scenes)
    assert all('/' not in f and not f.startswith('..') for f in files)
    assert writer.done == set(scenes)


def test_a_crash_while_opening_is_recovered(tmp_path):
    """A folder left without its settings (a crash between making it and
    writing them) is taken over, not an error."""
    out = str(tmp_path / 'labels.json')
    os.makedirs(out + '.partial')
    writer = LabelSetWriter(out, dict(label_set='x'))
    assert writer.done == set()
    assert osp.isfile(osp.join(out + '.partial', 'run.json'))


def test_write_label_set_resumes_and_records_provenance(tmp_path):
    frames = Frames(str(tmp_path))
    generator = CountingGenerator()
    out = str(tmp_path / 'labels.json')
    provenance = label_set_provenance(generator, frames, 'train')
    LabelSetWriter(out, provenance).add('scene1', {})  # finished before
    stats = write_label_set(generator, frames, out, 'train', progress=False)
    assert sorted(generator.labelled) == ['scene0', 'scene2']
    assert stats['fresh'] == 8 and stats['resumed_scenes'] == 1
    meta = load_map_json(out).meta
    assert meta['generator'] == dict(generator='CountingGenerator',
                                     offset=0.0)
    assert meta['source'] == dict(generator='test-frames', seed=0)
    assert meta['split'] == 'train' and meta['label_set'] == 'counting'
    assert meta['data_root'] == osp.abspath(str(tmp_path))


def test_ranks_share_the_scenes(tmp_path):
    """Three processes of one run (here threads with their own rank) label
    disjoint scenes; rank 0 writes the file once all are in; nobody waits
    at a barrier."""
    frames = Frames(str(tmp_path), scenes=7)
    out = str(tmp_path / 'labels.json')
    generators = [CountingGenerator() for _ in range(3)]
    results = [None] * 3

    def run(rank):
        results[rank] = write_label_set(
            generators[rank], frames, out, 'train', progress=False,
            rank=rank, world_size=3, poll_seconds=0.05)

    threads = [threading.Thread(target=run, args=(r,)) for r in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    done = [g.labelled for g in generators]
    assert sorted(sum(done, [])) == [f'scene{i}' for i in range(7)]
    assert all(len(d) in (2, 3) for d in done)
    labels = load_map_json(out).samples
    assert list(labels) == [info['token'] for info in frames.data_list]
    assert all(r['frames'] == 28 for r in results)
    assert not osp.exists(out + '.partial')


def test_no_label_set_is_written_into_a_gt_folder(tmp_path):
    for out in (tmp_path / 'gt' / 'train.json',
                tmp_path / 'gt' / 'parts' / 'train' / 'scene-1.json'):
        with pytest.raises(ValueError, match='gt/ folder'):
            LabelSetWriter(str(out), dict(label_set='x'))
    assert not (tmp_path / 'gt').exists()


class _CountingWithStats(CountingGenerator):
    """Counts its frames in ``stats``, as the round's labelers do."""

    def __init__(self):
        super().__init__()
        self.stats = dict(frames=0, scenes=0)

    def label_scene(self, scene):
        self.stats['frames'] += len(scene)
        self.stats['scenes'] += 1
        return super().label_scene(scene)


def test_forked_workers_write_what_one_process_writes(tmp_path):
    frames = Frames(str(tmp_path), scenes=5)
    alone, shared = str(tmp_path / 'alone.json'), str(tmp_path / 'w.json')
    write_label_set(_CountingWithStats(), frames, alone, 'train',
                    progress=False)
    generator = _CountingWithStats()
    stats = write_label_set(generator, frames, shared, 'train',
                            progress=False, workers=3)
    assert stats['fresh'] == 20 and stats['frames'] == 20
    with open(alone) as a, open(shared) as b:
        assert json.load(a)['samples'] == json.load(b)['samples']
    # this process labelled scenes 0 and 3; the workers' counts are added
    assert sorted(generator.labelled) == ['scene0', 'scene3']
    assert generator.stats == dict(frames=20, scenes=5)
    assert not osp.exists(shared + '.partial')
