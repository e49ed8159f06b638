# Argoverse 2 (sensor dataset), converted by `tools/create_data.py av2`
# (docs/datasets.md): 7 ring cameras, resized to one size for batching
# (MapQR's 0.3 scale of 2048 x 1550), frames at the LiDAR sweeps. The
# portrait front-centre camera (1550 x 2048) is squeezed to the same size
# (its intrinsics scaled to match: the geometry stays right, its aspect
# does not); its 2D labels, at the cameras' resolution, likewise to
# 2048 x 1550 for the PV head.
data_root = 'data/av2'
train_gt_file = data_root + '/gt/train.json'
ipm_label_file = data_root + '/labels/ipm_elevation_train.json'
dataset_type = 'AV2MapDataset'
pipeline = [
    dict(type='PackMapInputs', image_size=(464, 608), label_size=(1550, 2048))
]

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
