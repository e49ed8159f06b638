# The paper's MapQR recipe on Argoverse 2, 3D (ResNet-50, BEV 100 x 200,
# 6 decoder layers, 100 queries, 20 points, AdamW 6e-4 cosine, 6 epochs,
# batch 32 = 8 GPUs x 4), trained on the GT map: the fully supervised
# upper bound. Weak labels: see mapqr_r50_av2_3d_6e_ipm.py.
_base_ = [
    '../_base_/default_runtime.py', '../_base_/datasets/av2.py',
    '../_base_/models/mapqr_r50.py', '../_base_/schedules/adamw_cosine.py'
]
max_epochs = 6
warmup_iters = 200

model = dict(
    backbone=dict(init_cfg=dict(type='Pretrained',
                                checkpoint='checkpoints/resnet50.pth')))
train_dataloader = dict(dataset=dict(label_file={{_base_.train_gt_file}},
                                     supervised=True))
param_scheduler = [
    dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False, begin=0,
         end=warmup_iters),
    dict(type='CosineAnnealingLR', by_epoch=True, begin=0, end=max_epochs,
         T_max=max_epochs, eta_min_ratio=1e-3, convert_to_iter_based=True)
]
train_cfg = dict(max_epochs=max_epochs, val_interval=max_epochs)
auto_scale_lr = dict(enable=False, base_batch_size=32)
