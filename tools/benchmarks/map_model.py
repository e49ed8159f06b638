"""infer: map-model inference (``--config``, default the tiny MapQR; weights
from ``--checkpoint`` if given: they do not change the time) on one
generated hilly scene of ``--frames`` frames at the default resolution:
the latency of one frame at a time and the time per frame in batches of
4, data loading excluded. Commands and figures: docs/benchmarks.md.

train: the training iterations of ``--config`` (default the tiny MapQR GT
run: its model, optimizer, batch size, pipeline and thread governor hook)
on one generated hilly scene of ``--frames`` frames (its GT as labels),
``--warmup`` untimed iterations, then ``--iters`` timed: seconds per
iteration, split into data (loading, JPEG decoding, pipeline, collation),
forward (with the losses and assignment), backward and optimizer, and the
CPU seconds of all the process's threads per iteration.

profile: the same iterations under torch's profiler: forward seconds per
iteration of each of the model's parts (its top-level modules, and the
children of the BEV encoder and of the head's decoder), the backward and
optimizer seconds, and the operators taking the most self CPU time
(forward and backward together: seconds and calls per iteration). The
profiler's bookkeeping makes the iterations slower than ``train``'s; read
the shares, not the totals.
"""
import os
import time

import torch


def bench_infer(args):
    import tempfile

    from mmengine.config import Config
    from mmengine.dataset import pseudo_collate
    from mmengine.registry import init_default_scope
    from mmengine.runner import load_checkpoint

    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           create_synthetic)
    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.registry import MODELS
    init_default_scope('maprf')
    cfg = Config.fromfile(args.config)
    model = MODELS.build(cfg.model)
    if args.checkpoint:
        load_checkpoint(model, args.checkpoint, map_location='cpu')
    params = sum(p.numel() for p in model.parameters())
    figures = dict(benchmark='infer', config=args.config,
                   checkpoint=args.checkpoint, frames=args.frames,
                   parameters=params, threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        dataset = BaseMapDataset(
            root, 'infos/train.json', load_labels2d=False,
            pipeline=cfg.train_dataloader.dataset.pipeline)
        frames = [dataset[i] for i in range(len(dataset))]
    inputs = frames[0]['inputs']
    figures.update(cameras=inputs.shape[0],
                   image=f'{inputs.shape[3]}x{inputs.shape[2]}')
    model.eval()
    with torch.no_grad():
        model.test_step(pseudo_collate(frames[:1]))  # warm-up
        start = time.perf_counter()
        for frame in frames:
            model.test_step(pseudo_collate([frame]))
        figures['latency_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(frames), 4)
        start = time.perf_counter()
        for i in range(0, len(frames), 4):
            model.test_step(pseudo_collate(frames[i:i + 4]))
        figures['batch4_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(frames), 4)
    return figures


class TrainingLoop:
    """The config's training iterations (``BaseModel.train_step``'s steps)
    on one generated hilly scene of ``args.frames`` frames in ``root``,
    served with its GT as ``labels3d``: the config's model, optimizer and
    training loader (batch size, pipeline, workers), and its thread
    governor hook (``default_hooks.thread_governor``, if it has one) before
    each iteration, as in training."""

    def __init__(self, args, root):
        from mmengine.config import Config
        from mmengine.logging import MMLogger
        from mmengine.optim import build_optim_wrapper
        from mmengine.registry import init_default_scope
        from mmengine.runner import Runner

        from projects.maprf.data_preparation.synthetic import (
            WorldSettings, create_synthetic)
        from projects.maprf.datasets import BaseMapDataset
        from projects.maprf.registry import HOOKS, MODELS
        init_default_scope('maprf')
        # the optimizer's parameter log would break the one JSON line
        MMLogger.get_instance('benchmark', log_level='WARNING')
        cfg = Config.fromfile(args.config)
        torch.manual_seed(args.seed)
        self.model = MODELS.build(cfg.model)
        self.model.init_weights()
        self.model.train()
        self.optim = build_optim_wrapper(self.model, cfg.optim_wrapper)
        hook = cfg.default_hooks.get('thread_governor')
        self.governor = HOOKS.build(hook).governor if (
            hook and not args.no_governor) else None
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        train = cfg.train_dataloader
        dataset = BaseMapDataset(
            root, 'infos/train.json', label_file=f'{root}/gt/train.json',
            supervised=True,
            load_labels2d=train.dataset.get('load_labels2d', True),
            pipeline=train.dataset.pipeline)
        self.loader = Runner.build_dataloader(
            dict(batch_size=train.batch_size, num_workers=train.num_workers,
                 sampler=dict(type='DefaultSampler', shuffle=True),
                 dataset=dataset), seed=args.seed)
        self.batches = self._batches()

    def _batches(self):
        while True:
            yield from self.loader

    def time(self, iters):
        """Runs ``iters`` iterations.

        Returns:
            dict: seconds per iteration and per part: ``data`` (loading,
            decoding, pipeline, collation), ``forward`` (preprocessing,
            forward, losses and assignment), ``backward``, ``optimizer``
            (gradient clipping, step, zeroing); ``cpu_seconds_per_iter``
            (all threads of this process) and ``threads`` (torch's thread
            count at the end).
        """
        model, optim = self.model, self.optim
        parts = dict(data=0.0, forward=0.0, backward=0.0, optimizer=0.0)
        clock = time.perf_counter
        cpu = sum(os.times()[:2])
        start = clock()
        for _ in range(iters):
            if self.governor is not None:
                self.governor.step()
            t0 = clock()
            data = next(self.batches)
            t1 = clock()
            with optim.optim_context(model):
                losses = model(**model.data_preprocessor(data, True),
                               mode='loss')
            loss = model.parse_losses(losses)[0]
            t2 = clock()
            optim.backward(loss)
            t3 = clock()
            optim.step()
            optim.zero_grad()
            t4 = clock()
            for name, seconds in zip(parts, (t1 - t0, t2 - t1, t3 - t2,
                                             t4 - t3)):
                parts[name] += seconds
        figures = dict(seconds_per_iter=round((clock() - start) / iters, 4))
        figures.update({f'{name}_seconds_per_iter': round(seconds / iters, 4)
                        for name, seconds in parts.items()})
        figures.update(cpu_seconds_per_iter=round(
            (sum(os.times()[:2]) - cpu) / iters, 4),
                       threads=torch.get_num_threads())
        return figures


def bench_train(args):
    import tempfile
    figures = dict(benchmark='train', config=args.config, frames=args.frames,
                   iters=args.iters, max_threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        loop = TrainingLoop(args, root)
        loop.time(args.warmup)
        figures.update(loop.time(args.iters))
    figures.update(batch_size=loop.loader.batch_size,
                   thread_governor=loop.governor is not None)
    return figures


def _part_timers(model):
    """Forward-time accumulators on a model's parts: its top-level
    modules and, summed over the layers of its BEV encoder and of its
    head's decoder, their attention and feed-forward blocks (name ->
    seconds, filled by hooks; a block counts in its parent too)."""
    clock, seconds, handles = time.perf_counter, {}, []
    parts = [(n, m) for n, m in model.named_children()
             if n != 'data_preprocessor']
    for prefix in ('bev_encoder', 'head.decoder'):
        try:
            layers = model.get_submodule(f'{prefix}.layers')
        except AttributeError:
            continue
        parts += [(f'{prefix}.{n}', m) for layer in layers
                  for n, m in layer.named_children()
                  if n in ('self_attn', 'cross_attn', 'ffn')]
    for name, module in parts:
        seconds[name] = 0.0

        def before(_, __, name=name):
            seconds[name] -= clock()

        def after(_, __, ___, name=name):
            seconds[name] += clock()
        handles += [module.register_forward_pre_hook(before),
                    module.register_forward_hook(after)]
    return seconds, handles


def bench_profile(args):
    import tempfile

    from torch.profiler import ProfilerActivity, profile
    figures = dict(benchmark='profile', config=args.config,
                   frames=args.frames, iters=args.iters,
                   threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        loop = TrainingLoop(args, root)
        loop.time(args.warmup)
        seconds, handles = _part_timers(loop.model)
        with profile(activities=[ProfilerActivity.CPU]) as prof:
            figures.update(loop.time(args.iters))
        for h in handles:
            h.remove()
    figures['forward_seconds_by_part'] = {
        k: round(v / args.iters, 4) for k, v in seconds.items()}
    ops = sorted(prof.key_averages(), key=lambda e: -e.self_cpu_time_total)
    figures['top_ops'] = [
        dict(op=e.key, self_seconds_per_iter=round(
            e.self_cpu_time_total / 1e6 / args.iters, 4),
             calls_per_iter=round(e.count / args.iters, 1))
        for e in ops[:15]]
    return figures
