"""workers: the elevation-IPM label set of ``--frames`` generated frames
(scenes of 40 frames, the default world's; the generation is not timed)
written by one process and by ``--workers`` processes
(``write_label_set(..., workers=N)``, :func:`run_shares`), in seconds per
frame, their ratio, and whether the two label sets are the same.
"""
import json
import os.path as osp
import time

import torch

SCENE_FRAMES = 40


def bench_workers(args):
    import tempfile

    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           create_synthetic)
    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.label_generators import IPMLabeler, write_label_set
    from projects.maprf.utils import scene_workers
    workers = scene_workers(args.workers)
    scenes = max(1, -(-args.frames // SCENE_FRAMES))
    figures = dict(benchmark='workers', scenes=scenes,
                   frames=scenes * SCENE_FRAMES, workers=workers,
                   threads=torch.get_num_threads())
    samples = {}
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=SCENE_FRAMES),
                         dict(train=scenes), seed=args.seed, progress=False,
                         workers=workers)
        for processes in dict.fromkeys((1, workers)):
            # a new dataset: each run reads the 2D labels afresh
            dataset = BaseMapDataset(root, 'infos/train.json',
                                     load_images=False)
            out = osp.join(root, f'ipm_{processes}.json')
            start = time.perf_counter()
            write_label_set(IPMLabeler(mode='elevation'), dataset, out,
                            'train', progress=False, workers=processes)
            figures[f'seconds_per_frame_{processes}'] = round(
                (time.perf_counter() - start) / len(dataset), 4)
            with open(out) as f:
                samples[processes] = json.load(f)['samples']
    figures['speedup'] = round(figures['seconds_per_frame_1']
                               / figures[f'seconds_per_frame_{workers}'], 2)
    figures['same_labels'] = samples[1] == samples[workers]
    return figures
