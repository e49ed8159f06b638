# A tiny registered model on the toy world, 2 epochs on CPU in seconds:
# the smoke test of training, checkpoints, resume, distributed runs and the
# Chamfer-AP metric.
_base_ = ['../_base_/default_runtime.py', '../_base_/datasets/toy.py']

model = dict(type='ToyMapModel', hidden=128)

train_cfg = dict(by_epoch=True, max_epochs=2, val_interval=1)
val_cfg = dict()
test_cfg = dict()

optim_wrapper = dict(optimizer=dict(type='AdamW', lr=3e-3, weight_decay=0.01))
param_scheduler = [dict(type='CosineAnnealingLR', by_epoch=True, T_max=2)]
