"""ipm: IPM weak labelling (IPMLabeler, flat and elevation modes) of one
generated hilly scene of ``--frames`` frames at the default resolution;
the generation is not timed; reading the 2D labels is timed apart and is
part of each mode's time.
"""
import time

import torch


def bench_ipm(args):
    import tempfile

    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           create_synthetic)
    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.label_generators import IPMLabeler
    figures = dict(benchmark='ipm', frames=args.frames)
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        dataset = BaseMapDataset(root, 'infos/train.json',
                                 load_images=False)
        first = dataset[0]  # warm-up
        height, width = first['labels2d'][0]['semantic'].shape
        figures.update(image=f'{width}x{height}', cameras=len(first['cams']),
                       threads=torch.get_num_threads())
        start = time.perf_counter()
        for i in range(len(dataset)):
            dataset[i]
        figures['load_2d_labels_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(dataset), 4)
        for name, kwargs in (('flat', dict(mode='flat')),
                             ('elevation_plane', dict(surface='plane')),
                             ('elevation_trajectory',
                              dict(surface='trajectory'))):
            start = time.perf_counter()
            labels = IPMLabeler(**kwargs).label_dataset(dataset,
                                                        progress=False)
            seconds = time.perf_counter() - start
            figures[f'{name}_seconds_per_frame'] = round(
                seconds / len(dataset), 4)
            figures[f'{name}_elements_per_frame'] = round(
                sum(map(len, labels.values())) / len(dataset), 2)
    return figures
