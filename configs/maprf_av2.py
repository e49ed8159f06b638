# MapRF on Argoverse 2 (the paper's recipe, GPUs): MapQR R50 trained 6
# epochs per round, round 0 on elevation-IPM weak labels, then 3
# self-training rounds with Map-to-Ray Matching, +-2 s auxiliary rays and
# the paper's MC-NeRF (batch 24, AdamW 4.5e-4 cosine, 2 epochs).
# Needs data/av2 from `tools/create_data.py av2` (docs/datasets.md).
_base_ = [
    './mapqr/mapqr_r50_av2_3d_6e_ipm.py',
    './_base_/self_training/mc_nerf_paper.py'
]
rounds = 3
round_epochs = 6

custom_hooks = [
    dict(type='SelfTrainingHook', rounds=rounds, first_epochs=round_epochs)
]
train_cfg = dict(max_epochs=(rounds + 1) * round_epochs,
                 val_interval=round_epochs)
