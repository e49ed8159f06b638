# MapRF on nuScenes (the paper's recipe, GPUs): MapQR R50 trained 24 epochs
# per round, round 0 on elevation-IPM weak labels, then 3 self-training
# rounds with Map-to-Ray Matching, +-2 s auxiliary rays and the paper's
# MC-NeRF (batch 24, AdamW 4.5e-4 cosine, 8 epochs on nuScenes).
# Needs data/nuscenes from `tools/create_data.py nuscenes` (docs/datasets.md).
_base_ = [
    './mapqr/mapqr_r50_nuscenes_3d_24e_gt.py',
    './_base_/self_training/mc_nerf_paper.py'
]
rounds = 3
round_epochs = 24

label_set = dict(generator=dict(type='IPMLabeler', mode='elevation'))
train_dataloader = dict(dataset=dict(
    label_file='data/nuscenes/labels/ipm_elevation_train.json',
    supervised=False))
self_training = dict(nerf_train=dict(epochs=8.0))
custom_hooks = [
    dict(type='SelfTrainingHook', rounds=rounds, first_epochs=round_epochs)
]
train_cfg = dict(max_epochs=(rounds + 1) * round_epochs,
                 val_interval=round_epochs)
