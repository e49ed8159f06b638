# Runtime shared by every MapRF config.
default_scope = 'maprf'
custom_imports = dict(imports=['projects.maprf'], allow_failed_imports=False)

default_hooks = dict(
    timer=dict(type='IterTimerHook'),
    logger=dict(type='LoggerHook', interval=20),
    param_scheduler=dict(type='ParamSchedulerHook'),
    checkpoint=dict(type='CheckpointHook', interval=1, max_keep_ckpts=3),
    sampler_seed=dict(type='DistSamplerSeedHook'),
    # torch's CPU threads fitted to the cores other processes leave
    # (docs/benchmarks.md, "Training speed")
    thread_governor=dict(type='ThreadGovernorHook'))

env_cfg = dict(
    cudnn_benchmark=False,
    mp_cfg=dict(mp_start_method='fork', opencv_num_threads=0),
    # NCCL on GPU; projects.maprf.compat switches to gloo without CUDA.
    dist_cfg=dict(backend='nccl'))

# processes that share a one-process run's per-scene CPU work (the
# synthetic world, the label set, a self-training round's match and label
# stages): None, one per core (at most 8); 1 keeps it in the main process
scene_workers = None

log_processor = dict(type='LogProcessor', window_size=20, by_epoch=True)
log_level = 'INFO'
load_from = None
resume = False
randomness = dict(seed=0)
