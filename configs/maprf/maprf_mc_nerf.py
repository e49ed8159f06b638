# MapRF end to end at CPU size on the embedded synthetic world with the
# paper's field: the tiny MapQR trained 8 epochs on elevation-IPM weak
# labels (round 0), then 3 self-training rounds, each making pseudo labels
# with the MC-NeRF (configs/_base_/self_training/mc_nerf_cpu.py:
# Map-to-Ray Matching, +-2 s auxiliary rays) and fine-tuning the map model
# 2 epochs on them with a fresh optimizer and schedule. No 3D GT is read in
# training. This was the README's main job until 2026-12-25; on the
# default world its rounds run downhill (docs/benchmarks.md, "Self-training:
# the loop"), and the paper's ablations (configs/maprf/ablations/) are of
# this loop. Report: work_dirs/maprf_mc_nerf/self_training/report.md.
_base_ = [
    '../mapqr/mapqr_tiny_synthetic_ipm.py',
    '../_base_/self_training/mc_nerf_cpu.py'
]
rounds = 3
first_epochs = 8
round_epochs = 2

custom_hooks = [
    dict(type='SelfTrainingHook', rounds=rounds, first_epochs=first_epochs,
         round_epochs=round_epochs,
         round_param_scheduler=[
             dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False,
                  begin=0, end=100),
             dict(type='CosineAnnealingLR', by_epoch=True, begin=0,
                  end=round_epochs, T_max=round_epochs, eta_min_ratio=1e-3,
                  convert_to_iter_based=True)
         ])
]
train_cfg = dict(max_epochs=first_epochs + rounds * round_epochs,
                 val_interval=2)
