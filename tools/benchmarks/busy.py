"""busy: the same iterations quiet, then beside ``--competitors`` CPU-bound
processes that it starts (``python -c 'while True: pass'``) and kills,
then quiet again: seconds per iteration of each phase, CPU seconds, torch's
thread count at the end of each, and the busy / quiet ratio. ``--stage
nerf`` times a self-training round's MC-NeRF training instead (the steps
of :func:`train_nerf` on the scene and conditions of ``nerf``, with a
thread governor as a round has); ``--no-governor`` leaves torch's threads
alone (the training hook or the round's governor left out).
"""
import time

import torch

from .map_model import TrainingLoop
from .mc_nerf import NerfSteps


def bench_busy(args):
    import subprocess
    import sys
    import tempfile
    figures = dict(benchmark='busy', stage=args.stage, frames=args.frames,
                   iters=args.iters, competitors=args.competitors,
                   max_threads=torch.get_num_threads())
    if args.stage == 'nerf':
        figures.update(self_training=args.self_training)
    else:
        figures.update(config=args.config)
    with tempfile.TemporaryDirectory() as root:
        loop = (NerfSteps if args.stage == 'nerf' else TrainingLoop)(
            args, root)
        loop.time(args.warmup)
        phases = dict(quiet=loop.time(args.iters))
        competitors = [
            subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(args.competitors)]
        try:
            time.sleep(1.0)
            phases['busy'] = loop.time(args.iters)
        finally:
            for process in competitors:
                process.kill()
                process.wait()
        phases['quiet_after'] = loop.time(args.iters)
    for phase, result in phases.items():
        figures.update({f'{phase}_{key}': result[key] for key in (
            'seconds_per_iter', 'cpu_seconds_per_iter', 'threads')})
    figures.update(
        ratio=round(phases['busy']['seconds_per_iter'] /
                    phases['quiet']['seconds_per_iter'], 2),
        thread_governor=loop.governor is not None)
    return figures
