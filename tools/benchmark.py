"""Speed benchmarks; each prints one JSON line of figures.

    python tools/benchmark.py eval [--frames 6000] [--seed 0]
    python tools/benchmark.py render [--frames 100] [--seed 0]
        [--label-scale 3]
    python tools/benchmark.py world [--frames 30] [--seed 0]
    python tools/benchmark.py ipm [--frames 40] [--seed 0]
    python tools/benchmark.py infer [--config CFG] [--checkpoint CKPT]
        [--frames 20] [--seed 0]
    python tools/benchmark.py train [--config CFG] [--frames 40]
        [--iters 20] [--warmup 5] [--seed 0]
    python tools/benchmark.py profile [--config CFG] [--frames 40]
        [--iters 10] [--warmup 3] [--seed 0]
    python tools/benchmark.py busy [--config CFG] [--competitors 1]
        [--frames 40] [--iters 20] [--warmup 5] [--seed 0]
        [--stage train|nerf] [--no-governor]
    python tools/benchmark.py nerf [--self-training FILE] [--frames 20]
        [--seed 0]
    python tools/benchmark.py round [--frames 40] [--seed 0]
    python tools/benchmark.py workers [--frames 160] [--workers N]
        [--seed 0]

Each benchmark lives in its own module of ``tools/benchmarks/``, whose
docstring says what it times and what its figures mean: ``eval``
(``chamfer_eval.py``), ``render`` and ``world`` (``synthetic_world.py``),
``ipm`` (``ipm_labels.py``), ``infer``, ``train`` and ``profile``
(``map_model.py``), ``busy`` (``busy.py``), ``nerf`` (``mc_nerf.py``),
``round`` (``multi_view_round.py``) and ``workers``
(``scene_workers.py``).
Commands and measured figures: docs/benchmarks.md.
"""
import argparse
import json
import os
import platform

from benchmarks import BENCHMARKS

DEFAULT_SELF_TRAINING = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'configs', '_base_',
    'self_training', 'mc_nerf_cpu.py'))
DEFAULT_CONFIG = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'configs', 'mapqr',
    'mapqr_tiny_synthetic_gt.py'))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('benchmark', choices=sorted(BENCHMARKS))
    parser.add_argument('--frames', type=int, help='frames (scenes for '
                        'world); default: eval 6000, render 100, world 30, '
                        'ipm 40, infer 20, train and busy 40, nerf 20, '
                        'round 40, workers 160')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--label-scale', type=float,
                        help="render: 2D label size relative to the images "
                        "(default the world's)")
    parser.add_argument('--config', default=DEFAULT_CONFIG,
                        help='infer, train, busy: the model config')
    parser.add_argument('--checkpoint', help='infer: weights to load '
                        '(default: none, the config\'s initialization)')
    parser.add_argument('--iters', type=int, default=20,
                        help='train, busy: timed iterations (per phase)')
    parser.add_argument('--warmup', type=int, default=5,
                        help='train, busy: untimed iterations first')
    parser.add_argument('--competitors', type=int, default=1,
                        help='busy: competing CPU-bound processes')
    parser.add_argument('--stage', choices=('train', 'nerf'),
                        default='train', help='busy: what is timed, the '
                        "map model's training iterations or a round's "
                        'MC-NeRF training steps')
    parser.add_argument('--no-governor', action='store_true',
                        help='busy: without the thread governor')
    parser.add_argument('--workers', type=int,
                        help='workers: the processes against one (default: '
                        'one per core, at most 8)')
    parser.add_argument('--self-training', default=DEFAULT_SELF_TRAINING,
                        help='nerf: the config with the self_training '
                        'section')
    args = parser.parse_args()
    if args.frames is None:
        args.frames = dict(eval=6000, render=100, world=30, ipm=40,
                           infer=20, train=40, profile=40,
                           busy=20 if args.stage == 'nerf' else 40,
                           nerf=20, round=40, workers=160)[args.benchmark]
    figures = BENCHMARKS[args.benchmark](args)
    figures.update(
        cpu_count=os.cpu_count(), machine=platform.machine(),
        python=platform.python_version())
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
