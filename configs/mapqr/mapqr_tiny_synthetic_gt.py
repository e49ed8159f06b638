# The tiny MapQR trained on the synthetic world's GT map (the fully
# supervised upper bound), 2 cores. Evidence: docs/benchmarks.md.
_base_ = [
    '../_base_/default_runtime.py', '../_base_/datasets/synthetic.py',
    '../_base_/models/mapqr_tiny.py', '../_base_/schedules/adamw_cosine.py'
]
max_epochs = 8
warmup_iters = 200

model_pipeline = [dict(type='PackMapInputs')]
train_dataloader = dict(
    dataset=dict(label_file={{_base_.train_gt_file}}, supervised=True,
                 load_labels2d=False, pipeline=model_pipeline))
val_dataloader = dict(
    dataset=dict(load_labels2d=False, pipeline=model_pipeline))
test_dataloader = val_dataloader

optim_wrapper = dict(
    optimizer=dict(lr=1e-3),
    paramwise_cfg=dict(custom_keys=dict(backbone=dict(lr_mult=1.0))))
param_scheduler = [
    dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False, begin=0,
         end=warmup_iters),
    dict(type='CosineAnnealingLR', by_epoch=True, begin=0, end=max_epochs,
         T_max=max_epochs, eta_min_ratio=1e-3, convert_to_iter_based=True)
]
train_cfg = dict(max_epochs=max_epochs, val_interval=2)
default_hooks = dict(checkpoint=dict(interval=2))
