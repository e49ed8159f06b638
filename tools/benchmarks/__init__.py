"""The speed benchmarks of ``tools/benchmark.py``, one module per kind;
each ``bench_<name>(args)`` returns its figures (a JSON-ready dict)."""
from .busy import bench_busy
from .chamfer_eval import bench_eval
from .ipm_labels import bench_ipm
from .map_model import bench_infer, bench_profile, bench_train
from .mc_nerf import bench_nerf
from .multi_view_round import bench_round
from .scene_workers import bench_workers
from .synthetic_world import bench_render, bench_world

#: benchmark name -> its function
BENCHMARKS = dict(eval=bench_eval, render=bench_render, world=bench_world,
                  ipm=bench_ipm, infer=bench_infer, train=bench_train,
                  profile=bench_profile, busy=bench_busy, nerf=bench_nerf,
                  round=bench_round, workers=bench_workers)
