# The toy world: parametric map elements with noisy descriptions.
data_root = 'data/toy'
dataset_type = 'ToyMapDataset'

train_dataloader = dict(
    batch_size=16,
    num_workers=0,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(
        type=dataset_type, data_root=data_root, split='train',
        num_frames=512))
val_dataloader = dict(
    batch_size=16,
    num_workers=0,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(
        type=dataset_type, data_root=data_root, split='val', num_frames=64))
test_dataloader = val_dataloader

val_evaluator = dict(
    type='ChamferAPMetric', gt_file=data_root + '/gt/val.json', dims=(2, 3))
test_evaluator = val_evaluator
