# nuScenes keyframes, converted by `tools/create_data.py nuscenes`
# (docs/datasets.md): 6 cameras at MapQR's 0.5 scale of 1600 x 900, map
# elements with LiDAR-estimated heights.
data_root = 'data/nuscenes'
train_gt_file = data_root + '/gt/train.json'
dataset_type = 'NuScenesMapDataset'
pipeline = [dict(type='PackMapInputs', image_size=(450, 800))]

train_dataloader = dict(
    batch_size=4,
    num_workers=4,
    persistent_workers=True,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(
        type=dataset_type, data_root=data_root, split='train',
        pipeline=pipeline))
val_dataloader = dict(
    batch_size=4,
    num_workers=4,
    persistent_workers=True,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(
        type=dataset_type, data_root=data_root, split='val',
        load_labels2d=False, pipeline=pipeline, test_mode=True))
test_dataloader = val_dataloader

val_evaluator = dict(
    type='ChamferAPMetric', gt_file=data_root + '/gt/val.json', dims=(2, 3))
test_evaluator = val_evaluator
