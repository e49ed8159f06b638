# The embedded synthetic world (hilly roads, nuScenes-like 6-camera rig at
# 112 x 63, 2D labels at 3 x: 336 x 189, of every element within 60 m of
# the camera). Generated in data_root on first use; see docs/data.md.
data_root = 'data/synthetic'
# Label sets of the training split that configs name: the GT (the fully
# supervised upper bound only) and the elevation-IPM weak labels.
train_gt_file = data_root + '/gt/train.json'
ipm_label_file = data_root + '/labels/ipm_elevation_train.json'
world = dict(
    terrain='hilly', rig='nuscenes', image_scale=0.07, frames=40, fps=10.0)
scenes = dict(train=40, val=8)
synthetic = dict(
    type='SyntheticMapDataset',
    data_root=data_root,
    world=world,
    scenes=scenes)

train_dataloader = dict(
    batch_size=4,
    num_workers=0,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(synthetic, split='train'))
val_dataloader = dict(
    batch_size=4,
    num_workers=0,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(synthetic, split='val', test_mode=True))
test_dataloader = val_dataloader

val_evaluator = dict(
    type='ChamferAPMetric', gt_file=data_root + '/gt/val.json', dims=(2, 3))
test_evaluator = val_evaluator
