"""The MC-NeRF's training rays: for every frame, a fixed random pool of its
own and its auxiliary frames' labelled rays and of background rays
(pixels without a label), all in the frame's ego frame.

Auxiliary frames are found from the timestamps, at any offsets (default
-2 s and +2 s): the frame of the same scene whose timestamp is nearest to
``t + offset``, if it is within ``tolerance``, or the first beyond it at
least ``min_baseline`` away where the ego stood still
(:meth:`SceneFrames.neighbours`, as the IPM labels pick theirs).
Background rays are what keeps density off places where no element is (not
in the paper; docs/architecture.md, "Paper to code", Eq. 10): a density the
field puts on a background ray of any view renders a class there and costs.
"""
from typing import Dict, Iterator, Optional, Sequence, Tuple

import numpy as np
from tqdm import tqdm

from ...datasets import dataset_scenes
from ...structures import NO_CLASS, NO_INSTANCE, LabelledRays
from ...utils import atomic_write
from ..settings import RaySettings

__all__ = [
    'background_rays', 'frame_training_rays',
    'make_ray_pools', 'dump_ray_pools', 'load_ray_pools'
]


def background_rays(sample: dict, count: int,
                    rng: np.random.Generator) -> LabelledRays:
    """Rays of ``count`` pixels without a label, drawn uniformly over all
    the frame's cameras (class ``NO_CLASS``, instance ``NO_INSTANCE``).

    Args:
        sample (dict): the frame (sample contract, 2D labels loaded).
        count (int): rays wanted (fewer if the frame has fewer such
            pixels).
        rng (Generator): the random source.

    Returns:
        LabelledRays: in the frame's ego frame.
    """
    free = [labels['semantic'].ravel() == NO_CLASS
            for labels in sample['labels2d']]
    sizes = np.array([mask.sum() for mask in free])
    chosen = np.sort(rng.choice(sizes.sum(), min(count, sizes.sum()),
                                replace=False))
    starts = np.concatenate([[0], np.cumsum(sizes)])
    marked = []
    for k, mask in enumerate(free):
        # the chosen free pixels of camera k, marked as labels of one
        # instance so that LabelledRays.from_sample makes their rays
        mine = chosen[(chosen >= starts[k]) & (chosen < starts[k + 1])]
        picked = np.zeros(mask.size, bool)
        picked[np.flatnonzero(mask)[mine - starts[k]]] = True
        shape = sample['labels2d'][k]['semantic'].shape
        marked.append(dict(semantic=np.where(picked, 0, NO_CLASS).astype(
            np.uint8).reshape(shape), instance=picked.astype(
                np.int32).reshape(shape)))
    rays = LabelledRays.from_sample(dict(sample, labels2d=marked))
    rays.classes[:] = NO_CLASS
    rays.instances[:] = NO_INSTANCE
    return rays


def frame_training_rays(samples: Sequence[dict], labelled: int,
                        background: int,
                        rng: np.random.Generator) -> LabelledRays:
    """A frame's training rays: ``labelled`` of the labelled rays of the
    frame and its auxiliary frames together, and ``background`` rays of
    unlabelled pixels shared among them, all in the frame's ego frame.

    Args:
        samples (Sequence[dict]): the frame, then its auxiliary frames
            (sample contract, 2D labels loaded).
        labelled (int): labelled rays drawn (all, if there are fewer).
        background (int): background rays drawn.
        rng (Generator): the random source.

    Returns:
        LabelledRays: ``frames`` indexes ``samples`` (0: the frame).
    """
    rays = LabelledRays.from_frames(samples)
    rays = rays.select(np.sort(rng.choice(len(rays), min(labelled,
                                                         len(rays)),
                                          replace=False)))
    world2ref = np.linalg.inv(np.asarray(samples[0]['ego2global']))
    share = np.diff(np.linspace(0, background, len(samples) + 1).round())
    parts = [rays]
    for index, (sample, count) in enumerate(zip(samples, share)):
        free = background_rays(sample, int(count), rng)
        if index:
            free = free.transformed(
                world2ref @ np.asarray(sample['ego2global']))
        free.frames[:] = index
        parts.append(free)
    out = LabelledRays.concatenate(parts)
    out.tokens = [s['token'] for s in samples]
    return out


def _scene_pools(scene, settings: RaySettings):
    for info in scene.infos:
        # one random stream per frame: pools do not depend on the order
        rng = np.random.default_rng([settings.seed, *map(ord, info['token'])])
        samples = [scene.sample(info['token'])] + [
            scene.sample(t) for t in scene.neighbours(
                info, settings.min_baseline, settings.aux_offsets,
                settings.tolerance)]
        yield info['token'], frame_training_rays(
            samples, settings.labelled, settings.background, rng)


def make_ray_pools(dataset, settings: Optional[RaySettings] = None,
                   progress: bool = True
                   ) -> Iterator[Tuple[str, LabelledRays]]:
    """The training rays of every frame of a dataset split, scene by scene
    (see :func:`frame_training_rays`).

    Args:
        dataset: frames with 2D labels (see :class:`SceneFrames`).
        settings (RaySettings, optional): offsets, counts, tolerance,
            baseline and seed (default: the defaults).
        progress (bool): show a progress bar.

    Yields:
        tuple: token and its rays, in scene order.
    """
    settings = settings or RaySettings()
    bar = tqdm(total=len(dataset.data_list), desc='training rays',
               unit='frame', disable=not progress)
    with bar:
        for scene in dataset_scenes(dataset):
            for token, rays in _scene_pools(scene, settings):
                bar.update(1)
                yield token, rays


_POOL_FIELDS = ('origins', 'directions', 'classes', 'instances', 'cameras',
                'frames')


def dump_ray_pools(path: str, pools: Dict[str, LabelledRays]) -> None:
    """Writes ray pools as one NumPy file (no pickled objects), atomically.

    Args:
        path (str): the ``.npz`` file.
        pools (dict): token -> LabelledRays.
    """
    tokens = list(pools)
    arrays = {name: np.concatenate([getattr(pools[t], name) for t in tokens])
              for name in _POOL_FIELDS} if tokens else {
                  name: np.zeros(0) for name in _POOL_FIELDS}
    arrays['origins'] = arrays['origins'].astype(np.float32)
    arrays['directions'] = arrays['directions'].astype(np.float32)
    with atomic_write(path, 'wb') as f:
        np.savez(f, tokens=np.array(tokens, dtype=str),
                 counts=np.array([len(pools[t]) for t in tokens], np.int64),
                 **arrays)


def load_ray_pools(path: str) -> Dict[str, LabelledRays]:
    """Reads ray pools written by :func:`dump_ray_pools`.

    Raises:
        ValueError: not such a file (naming it).
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in
                      ('tokens', 'counts') + _POOL_FIELDS}
    except (KeyError, ValueError, OSError) as e:
        raise ValueError(f'{path}: not a ray-pool file ({e})') from None
    starts = np.concatenate([[0], np.cumsum(arrays['counts'])])
    out = {}
    for i, token in enumerate(arrays['tokens'].tolist()):
        part = slice(starts[i], starts[i + 1])
        count = starts[i + 1] - starts[i]
        out[token] = LabelledRays(
            *(arrays[name][part] for name in _POOL_FIELDS[:5]),
            np.zeros((count, 2), np.int64), arrays['frames'][part])
    return out
