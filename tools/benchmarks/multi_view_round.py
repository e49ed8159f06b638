"""round: the match and label stages of a multi-view self-training round
(the matcher and labeler of ``configs/maprf_synthetic.py``'s
``self_training``: Map-to-Ray Matching, then ``MultiViewLabeler``) on one
generated hilly scene of ``--frames`` frames, in seconds per frame. The
conditions are the scene's GT elements moved by 1.0 m (x, y) and 0.5 m (z)
std per element (:func:`gt_predictions`, as ``tools/nerf_oracle.py
--offset-xy 1.0 --offset-z 0.5``), the previous label set the scene's
elevation-IPM labels; neither is timed, nor is the generation. Each
stage reads the 2D labels afresh (a new scene, its frame cache empty), as
in a round, and that reading is part of its time.
"""
import copy
import os
import time

import torch

MAIN_JOB = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', '..', 'configs',
    'maprf_synthetic.py'))


def _fresh_scene(dataset):
    """The dataset's one scene, with an empty frame cache."""
    from projects.maprf.datasets import dataset_scenes
    return next(iter(dataset_scenes(dataset)))


def bench_round(args):
    import tempfile

    from mmengine.config import Config

    from projects.maprf.analysis.oracle_round import gt_predictions
    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           create_synthetic)
    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.evaluation import load_gt
    from projects.maprf.label_generators import IPMLabeler
    from projects.maprf.registry import LABEL_GENERATORS, MATCHERS
    from projects.maprf.structures import LabelledRays
    spec = Config.fromfile(MAIN_JOB).self_training
    figures = dict(benchmark='round', frames=args.frames,
                   matcher=spec.matcher['type'], labeler=spec.labeler['type'],
                   threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        dataset = BaseMapDataset(root, 'infos/train.json',
                                 load_images=False)
        previous = IPMLabeler().label_scene(_fresh_scene(dataset))
        predictions = {p.token: p for p in gt_predictions(
            load_gt(f'{root}/gt/train.json'), dataset.data_list, 20,
            offset_xy=1.0, offset_z=0.5, seed=args.seed)}
        matcher = MATCHERS.build(copy.deepcopy(spec.matcher))
        scene = _fresh_scene(dataset)
        start = time.perf_counter()
        matches = {token: matcher.match(
            predictions[token],
            LabelledRays.from_sample(scene.sample(token)))
            for token in scene.tokens}
        match_seconds = time.perf_counter() - start
        labeler = LABEL_GENERATORS.build(
            copy.deepcopy(spec.labeler), default_args=dict(
                predictions=predictions, matches=matches, previous=previous))
        scene = _fresh_scene(dataset)
        start = time.perf_counter()
        labels = labeler.label_scene(scene)
        label_seconds = time.perf_counter() - start
    frames = len(scene)
    figures.update(
        match_seconds_per_frame=round(match_seconds / frames, 4),
        label_seconds_per_frame=round(label_seconds / frames, 4),
        kept_per_frame=round(sum(len(m.kept) for m in matches.values())
                             / frames, 2),
        moved_per_frame=round(labeler.stats['moved'] / frames, 2),
        elements_per_frame=round(sum(map(len, labels.values())) / frames,
                                 2))
    return figures
