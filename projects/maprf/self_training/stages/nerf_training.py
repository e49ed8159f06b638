"""Training the MC-NeRF over a whole split (one generalisable field, its
own loop through mmengine's optimizer wrapper and parameter schedulers;
the map model is not involved: its predictions are fixed inputs), and
saving and loading its weights safely."""
import copy
import math
import os.path as osp
import pickle
import time
from typing import Dict, Optional, Sequence

import numpy as np
import torch
from mmengine.optim import build_optim_wrapper
from tqdm import tqdm

from ...compat import safe_torch_load
from ...registry import PARAM_SCHEDULERS
from ...structures import NO_CLASS, LabelledRays, MapPrediction
from ...utils import ThreadGovernor, atomic_write, governed
from ..settings import NeRFTrainSettings

__all__ = ['ray_batch', 'training_step', 'train_nerf', 'save_nerf',
           'load_nerf']

#: images (frame x source frame x camera) per frame of a batch, at most.
_IMAGES_PER_FRAME = 1 << 20


def ray_batch(pools: Sequence[LabelledRays], device=None) -> dict:
    """Tensors of the rays of B frames, for :meth:`MCNeRF.render` and
    :meth:`MCNeRF.loss`.

    Args:
        pools (Sequence[LabelledRays]): each frame's rays, in its ego
            frame.
        device (torch.device, optional): where the tensors go.

    Returns:
        dict: ``origins`` (M, 3) and ``directions`` (M, 3) float32,
        ``frames`` (M,) the batch index, ``classes`` (M,) (background
        ``NO_CLASS``), ``instances`` (M,) and ``images`` (M,) an id per
        (batch frame, source frame, camera).
    """
    frames = np.concatenate([np.full(len(p), b) for b, p in enumerate(pools)]
                            ) if pools else np.zeros(0, np.int64)
    rays = LabelledRays.concatenate(list(pools))
    images = (frames * _IMAGES_PER_FRAME + rays.frames * 1024 +
              rays.cameras)

    def tensor(values, dtype):
        return torch.as_tensor(np.asarray(values), dtype=dtype,
                               device=device)

    return dict(origins=tensor(rays.origins, torch.float32),
                directions=tensor(rays.directions, torch.float32),
                frames=tensor(frames, torch.long),
                classes=tensor(rays.classes, torch.long),
                instances=tensor(rays.instances, torch.long),
                images=tensor(images, torch.long))


def training_step(nerf, optim_wrapper, rays: dict,
                  conditions: Sequence[MapPrediction]) -> float:
    """One optimisation step of the field on a batch of frames.

    Args:
        nerf (MCNeRF): the field.
        optim_wrapper (OptimWrapper): its optimizer (mmengine's wrapper).
        rays (dict): the frames' rays (:func:`ray_batch`).
        conditions (Sequence[MapPrediction]): the frames' kept predictions,
            in batch order.

    Returns:
        float: the loss before the step.
    """
    points = nerf.neural_points(conditions)
    renderings = nerf.render(rays['origins'], rays['directions'],
                             rays['frames'], points)
    loss = sum(nerf.loss(renderings, rays['classes'], rays['instances'],
                         rays['images']).values())
    optim_wrapper.update_params(loss)
    return loss.item()


def _draw(pool: LabelledRays, count: Optional[int],
          rng: np.random.Generator) -> LabelledRays:
    if count is None or count >= len(pool):
        return pool
    return pool.select(np.sort(rng.choice(len(pool), count, replace=False)))


def _optimizer(nerf, settings: NeRFTrainSettings, steps: int):
    """The field's optimizer wrapper and its schedule over ``steps``."""
    wrapper = build_optim_wrapper(nerf, dict(
        type='OptimWrapper', optimizer=copy.deepcopy(settings.optimizer)))
    schedule = PARAM_SCHEDULERS.build(dict(
        copy.deepcopy(settings.scheduler), optimizer=wrapper, begin=0,
        end=max(steps, 1), by_epoch=False))
    return wrapper, schedule


def train_nerf(nerf, pools: Dict[str, LabelledRays],
               conditions: Dict[str, MapPrediction],
               settings: Optional[NeRFTrainSettings] = None,
               progress: bool = True,
               governor: Optional[ThreadGovernor] = None) -> dict:
    """Trains the MC-NeRF on every frame of a split that has conditions.

    Each step takes ``batch_frames`` frames (shuffled, epoch after epoch),
    their neural points (from their kept predictions) and
    ``rays_per_frame`` rays drawn from each frame's pool, through
    mmengine's ``OptimWrapper`` with the settings' optimizer and parameter
    scheduler (stepped per step).

    Args:
        nerf (MCNeRF): the field, trained in place.
        pools (dict): token -> the frame's training rays
            (:func:`make_ray_pools`).
        conditions (dict): token -> the frame's kept predictions (with
            instance features); frames without any are skipped (their rays
            meet no neural point).
        settings (NeRFTrainSettings, optional): epochs, batch, rays, seed,
            optimizer and schedule (default: the defaults).
        progress (bool): show a progress bar.
        governor (ThreadGovernor, optional): stepped before each step.

    Returns:
        dict: ``steps``, ``frames`` trained on, ``skipped`` frames,
        ``seconds``, ``rays_per_second``, ``loss_first`` and ``loss_last``
        (mean of the first and last tenth of the steps) and ``losses``
        (per step).
    """
    settings = settings or NeRFTrainSettings()
    batch_frames = settings.batch_frames
    tokens = [t for t in pools
              if t in conditions and len(conditions[t].elements)]
    skipped = len(pools) - len(tokens)
    if not settings.background:
        pools = {t: pools[t].select(pools[t].classes != NO_CLASS)
                 for t in tokens}
    rng = np.random.default_rng(settings.seed)
    per_epoch = math.ceil(len(tokens) / batch_frames)
    # rounded first: (29 / 7) * 7 is 29.000000000000004, which ceil
    # would make 30 steps instead of 29
    steps = (max(1, math.ceil(round(settings.epochs * per_epoch, 9)))
             if tokens else 0)
    optimizer, schedule = _optimizer(nerf, settings, steps)
    nerf.train()
    losses, rays_seen = [], 0
    order = []
    start = time.perf_counter()
    for _ in governed(tqdm(range(steps), desc='train MC-NeRF', unit='step',
                           disable=not progress), governor):
        if len(order) < batch_frames:
            order += [tokens[i] for i in rng.permutation(len(tokens))]
        batch, order = order[:batch_frames], order[batch_frames:]
        rays = ray_batch([_draw(pools[t], settings.rays_per_frame, rng)
                          for t in batch], nerf.device)
        losses.append(training_step(nerf, optimizer, rays,
                                    [conditions[t] for t in batch]))
        schedule.step()
        rays_seen += len(rays['frames'])
    seconds = time.perf_counter() - start
    tenth = max(1, len(losses) // 10)
    return dict(steps=steps, frames=len(tokens), skipped=skipped,
                seconds=round(seconds, 1),
                rays_per_second=round(rays_seen / max(seconds, 1e-9), 1),
                loss_first=float(np.mean(losses[:tenth])) if losses else None,
                loss_last=float(np.mean(losses[-tenth:])) if losses else None,
                losses=[round(v, 5) for v in losses])


def save_nerf(nerf, path: str) -> None:
    """Writes the field's weights (a state dict of tensors) atomically."""
    with atomic_write(path, 'wb') as f:
        torch.save(nerf.state_dict(), f)


def load_nerf(nerf, path: str):
    """Loads weights written by :func:`save_nerf` (through
    :func:`safe_torch_load`: nothing but tensors is unpickled).

    Returns:
        the field, in eval mode.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a state dict of this field (naming the file).
    """
    if not osp.isfile(path):
        raise FileNotFoundError(f'MC-NeRF weights not found: {path}')
    try:
        nerf.load_state_dict(safe_torch_load(path, nerf.device))
    except (RuntimeError, EOFError, pickle.UnpicklingError) as e:
        raise ValueError(f'{path}: not MC-NeRF weights of this '
                         f'configuration ({e})') from None
    return nerf.eval()
