"""Small stand-ins for label-set tests: frames of a few scenes (the parts
of the sample contract a generator walks through) and a generator that
records which scenes it labelled."""
import threading

import numpy as np

from projects.maprf.label_generators import BaseLabelGenerator
from projects.maprf.structures import MapElements


class Frames:
    """``scenes`` scenes of ``frames`` frames each, ego moving along x."""

    def __init__(self, data_root, scenes=3, frames=4, split='train'):
        self.data_root = data_root
        self.split = split
        self.data_meta = dict(generator='test-frames', seed=0)
        self.data_list = []
        for s in range(scenes):
            for f in range(frames):
                pose = np.eye(4)
                pose[0, 3] = f
                self.data_list.append(dict(
                    token=f'scene{s}/{f:03d}', scene=f'scene{s}',
                    frame_index=f, ego2global=pose.tolist(),
                    neighbours={'1.0': f'scene{s}/{f + 1:03d}'
                                if f + 1 < frames else None}))
        self._index = {info['token']: i
                       for i, info in enumerate(self.data_list)}

    def __len__(self):
        return len(self.data_list)

    def __getitem__(self, index):
        return dict(self.data_list[index])

    def index_of(self, token):
        return self._index[token]


class CountingGenerator(BaseLabelGenerator):
    """One divider per frame at y = the frame index; records its scenes."""

    label_set = 'counting'

    def __init__(self, offset=0.0):
        self.offset = offset
        self.labelled = []
        self._lock = threading.Lock()

    def settings(self):
        return dict(generator='CountingGenerator', offset=self.offset)

    def label_scene(self, scene):
        with self._lock:
            self.labelled.append(scene.name)
        out = {}
        for info in scene.infos:
            y = info['frame_index'] + self.offset
            out[info['token']] = MapElements(
                [0], np.array([[[0.0, y, 0.0], [5.0, y, 0.0]]]))
        return out
