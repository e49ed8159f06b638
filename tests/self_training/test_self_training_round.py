"""SelfTrainingRound: its long stages (prediction, the field's training,
labelling) step the thread governor it is given, as training iterations
do, so that a round beside another process follows the load."""
import math

import torch
from mmengine.config import Config
from mmengine.registry import init_default_scope

from projects.maprf.self_training import SelfTrainingRound


class CountingGovernor:
    """A governor that counts its steps and leaves the threads alone."""

    def __init__(self):
        self.steps = 0

    def step(self):
        self.steps += 1
        return torch.get_num_threads()


def _round_config(path, root, **options):
    """``path``'s config on the one-scene world ``root``, every prediction
    of the untrained model kept by the matcher."""
    init_default_scope('maprf')
    cfg = Config.fromfile(path)
    cfg.merge_from_dict({
        'train_dataloader.dataset.data_root': root,
        'train_dataloader.dataset.world.frames': 20,
        'train_dataloader.dataset.scenes': dict(train=1, val=1),
        'self_training.matcher.min_score': 0.0,
        'self_training.matcher.max_geometric_cost': 100.0, **options})
    return cfg


def test_every_long_stage_steps_the_governor(repo_root, round_inputs,
                                             tmp_path):
    root, checkpoint = round_inputs
    cfg = _round_config(
        f'{repo_root}/configs/maprf/maprf_mc_nerf.py', root, **{
            'self_training.rays.labelled': 64,
            'self_training.rays.background': 64,
            'self_training.nerf_train.batch_frames': 4,
            'self_training.labeler.max_rays': 128,
            # forked scene workers run with fixed threads instead
            'scene_workers': 1})
    governor = CountingGovernor()
    report = SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r1.json'),
                               progress=False, governor=governor).run()
    stages = report['stages']
    assert stages['nerf']['steps'] == 5  # 20 frames, 4 a step
    batches = math.ceil(stages['predict']['frames']
                        / cfg.self_training.predict.batch_size)
    # a step per prediction batch, per training step, per labelled scene
    assert governor.steps == batches + stages['nerf']['steps'] + 1


def test_a_matcher_never_matches_against_the_gt(repo_root, round_inputs,
                                                tmp_path):
    """A matcher that reads the previous label set refuses one that no
    weak labeller made (here a copy of the GT, as a *_gt.py config would
    hand it), naming the file; the GT itself is not even read."""
    import json
    import os
    import shutil

    import numpy as np
    import pytest

    from projects.maprf.structures import (GT_MARKER, GTAccessError,
                                           MapJSONSample, dump_map_json)
    root, checkpoint = round_inputs
    init_default_scope('maprf')
    cfg = Config.fromfile(f'{repo_root}/configs/maprf/ablations/'
                          'maprf_matcher_hierarchical.py')
    gt_like = str(tmp_path / 'train.json')
    dump_map_json(gt_like, [MapJSONSample(
        f'syn-train-0000/{i:03d}', [0], [np.array([[0, 0, 0], [5, 0, 0.]])])
        for i in range(20)], meta=dict(source='GT'), with_scores=False)
    cfg.merge_from_dict({
        'train_dataloader.dataset.data_root': root,
        'train_dataloader.dataset.world.frames': 20,
        'train_dataloader.dataset.scenes': dict(train=1, val=1)})
    with pytest.raises(ValueError, match='records no weak labeller') as info:
        SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r1.json'),
                          previous_labels=gt_like, progress=False).run()
    assert gt_like in str(info.value)
    # a file in a gt/ folder, or marked as the GT wherever it lies, is
    # refused before it is read (the round's weak-supervision scope)
    os.makedirs(tmp_path / 'gt')
    for path in (str(tmp_path / 'gt' / 'train.json'),
                 str(tmp_path / 'marked.json')):
        shutil.copy(gt_like, path)
        if 'marked' in path:
            with open(path) as f:
                raw = json.load(f)
            raw['meta'][GT_MARKER] = True
            with open(path, 'w') as f:
                json.dump(raw, f)
        with pytest.raises(GTAccessError, match='self-training round 1'):
            SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r1.json'),
                              previous_labels=path, progress=False).run()
    # the round never falls back to the config's training label set
    cfg.train_dataloader.dataset.label_file = gt_like
    with pytest.raises(ValueError, match='give the round its '
                       'previous_labels'):
        SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r2.json'),
                          progress=False).run()


def test_a_multi_view_round_labels_from_the_previous_round(
        repo_root, round_inputs, tmp_path):
    """The multi-view labeler reads the previous round's label set (its
    instance ids): without one the round is refused; round 1 labels from
    the IPM labels, round 2 from round 1's, and each set records which
    set it came from and the instance of every element."""
    import json
    import os

    import pytest

    from projects.maprf.label_generators import IPMLabeler, write_label_set
    from projects.maprf.registry import DATASETS
    from projects.maprf.structures import load_map_json
    from projects.maprf.utils import file_digest
    root, checkpoint = round_inputs
    cfg = _round_config(f'{repo_root}/configs/maprf_synthetic.py',
                        root)
    with pytest.raises(ValueError, match='MultiViewLabeler labels from the '
                       'previous round\'s label set'):
        SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r1.json'),
                          progress=False).run()
    ipm = str(tmp_path / 'ipm.json')
    frames = DATASETS.build(dict(cfg.train_dataloader.dataset, label_file=None,
                                 pipeline=[], load_images=False,
                                 load_labels2d=True, test_mode=False))
    write_label_set(IPMLabeler(mode='flat'), frames, ipm, 'train',
                    progress=False)
    # a set made before instance ids were recorded: refused, naming it,
    # before the first stage runs
    bare = str(tmp_path / 'bare.json')
    with open(ipm) as f:
        raw = json.load(f)
    for sample in raw['samples']:
        for element in sample['elements']:
            del element['instance']
    with open(bare, 'w') as f:
        json.dump(raw, f)
    with pytest.raises(ValueError, match='records none') as info:
        SelfTrainingRound(cfg, checkpoint, str(tmp_path / 'r0.json'),
                          previous_labels=bare, progress=False).run()
    assert bare in str(info.value)
    assert not os.path.exists(tmp_path / 'r0.json.round' /
                              'predict.stage.json')
    previous = ipm
    for r in (1, 2):
        out = str(tmp_path / f'r{r}.json')
        SelfTrainingRound(cfg, checkpoint, out, previous_labels=previous,
                          round_index=r, progress=False).run()
        labels = load_map_json(out)
        generator = labels.meta['generator']
        assert generator['previous_labels'] == previous
        assert generator['previous_labels_digest'] == file_digest(previous)
        samples = list(labels.samples.values())
        assert sum(len(s) for s in samples) > 0
        assert all(s.instances is not None and (s.instances > 0).all()
                   for s in samples if len(s))
        previous = out
