# The paper's MapQR recipe on nuScenes, 3D heights from LiDAR (ResNet-50,
# BEV 100 x 200, 6 decoder layers, 100 queries, 20 points, AdamW 6e-4
# cosine, 24 epochs, batch 32 = 8 GPUs x 4), trained on the GT map: the
# fully supervised upper bound.
_base_ = [
    '../_base_/default_runtime.py', '../_base_/datasets/nuscenes.py',
    '../_base_/models/mapqr_r50.py', '../_base_/schedules/adamw_cosine.py'
]
max_epochs = 24
# MapQR's nuScenes range: 60 m along x (forward), 30 m along y, z +-2 m
pc_range = [-30.0, -15.0, -2.0, 30.0, 15.0, 2.0]

model = dict(
    backbone=dict(init_cfg=dict(type='Pretrained',
                                checkpoint='checkpoints/resnet50.pth')),
    bev_encoder=dict(
        pc_range=pc_range,
        heights=[-1.75, -1.25, -0.75, -0.25, 0.25, 0.75, 1.25, 1.75]),
    head=dict(pc_range=pc_range),
    bev_seg_head=dict(pc_range=pc_range))
train_dataloader = dict(dataset=dict(label_file={{_base_.train_gt_file}},
                                     supervised=True))
train_cfg = dict(max_epochs=max_epochs, val_interval=max_epochs)
auto_scale_lr = dict(enable=False, base_batch_size=32)
