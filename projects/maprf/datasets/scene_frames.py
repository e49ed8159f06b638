"""SceneFrames: the frames of one scene of a dataset, in order, with their
neighbours, loaded on demand (what a label generator walks through), and
the one lookup of a frame's auxiliary frames (the IPM labels' scoring
frames, the MC-NeRF's and the multi-view labeler's other views)."""
from typing import Dict, Iterator, List, Optional, Sequence

import numpy as np

__all__ = ['MIN_BASELINE', 'SceneFrames', 'dataset_scenes',
           'frames_at_offsets']

#: Loaded frames kept per scene (a frame and its neighbours are reused).
_CACHE_SIZE = 64
#: Where the ego stood still, auxiliary frames are the first at least this
#: far away, metres (the default of every user of :meth:`neighbours`).
MIN_BASELINE = 4.0


def frames_at_offsets(timestamps: np.ndarray, offsets: Sequence[float],
                      tolerance: float = 0.25) -> np.ndarray:
    """The frames at time offsets from each frame of one scene.

    Args:
        timestamps (ndarray): (T,) the scene's frame times, seconds.
        offsets (Sequence[float]): O offsets, seconds.
        tolerance (float): the most a found frame's time may differ from
            ``t + offset``, seconds.

    Returns:
        ndarray: (T, O) int64 frame indices, -1 where none is close
        enough (or the offset is 0: the frame itself is not auxiliary).
    """
    times = np.asarray(timestamps, np.float64)
    offsets = np.asarray(offsets, np.float64)
    if not len(times) or not len(offsets):
        return np.full((len(times), len(offsets)), -1, np.int64)
    order = np.argsort(times, kind='stable')
    target = times[:, None] + offsets[None]
    right = np.clip(np.searchsorted(times[order], target), 1,
                    max(len(times) - 1, 1))
    left = right - 1
    pick = np.where(np.abs(times[order][left] - target) <=
                    np.abs(times[order][right] - target), left, right)
    found = order[pick]
    close = np.abs(times[found] - target) <= tolerance
    return np.where(close & (offsets[None] != 0), found, -1)


class SceneFrames:
    """One scene of a dataset (any object with ``data_list``, ``index_of``
    and item access returning the sample contract, e.g.
    :class:`BaseMapDataset`).

    Args:
        dataset: the dataset.
        name (str): the scene's name.
        indices (Sequence[int]): its frames' indices in the dataset.
    """

    def __init__(self, dataset, name: str, indices: Sequence[int]):
        self.dataset = dataset
        self.name = name
        self.infos: List[dict] = sorted(
            (dataset.data_list[i] for i in indices),
            key=lambda info: info['frame_index'])
        self._known = {info['token'] for info in dataset.data_list}
        self._cache: Dict[str, dict] = {}

    def __len__(self) -> int:
        return len(self.infos)

    @property
    def tokens(self) -> List[str]:
        """The frames' tokens, in frame order."""
        return [info['token'] for info in self.infos]

    @property
    def poses(self) -> np.ndarray:
        """(T, 4, 4) the frames' ego2global poses, in frame order."""
        return np.array([info['ego2global'] for info in self.infos],
                        np.float64)

    @property
    def data_meta(self) -> dict:
        """The data root's own description (``BaseMapDataset.data_meta``;
        empty where the dataset has none)."""
        return dict(getattr(self.dataset, 'data_meta', None) or {})

    def sample(self, token: str) -> dict:
        """The sample contract of one frame (cached)."""
        if token not in self._cache:
            if len(self._cache) >= _CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[token] = self.dataset[self.dataset.index_of(token)]
        return self._cache[token]

    def neighbours(self, info: dict, min_baseline: float = 0.0,
                   offsets: Optional[Sequence[float]] = None,
                   tolerance: float = 0.25) -> List[str]:
        """The tokens of a frame's auxiliary frames that are in the
        dataset: at its neighbour offsets (the sample contract's
        ``neighbours``), or at ``offsets`` from its timestamp.

        Args:
            info (dict): the frame's info.
            min_baseline (float): where the ego moved less than this from
                the frame to an auxiliary frame (it stood still, or crept),
                the first frame beyond it, in the same direction of time,
                that lies at least this far from the frame takes its place
                (the auxiliary frame stays where no frame does); one that
                duplicates another is dropped. Metres; 0 keeps the offsets
                as they are.
            offsets (Sequence[float], optional): time offsets, seconds
                (None: the info's ``neighbours``).
            tolerance (float): see :func:`frames_at_offsets`, seconds.
        """
        order = self.tokens
        at = order.index(info['token'])
        if offsets is None:
            tokens = [t for t in info['neighbours'].values()
                      if t is not None and t in self._known]
        else:
            times = np.array([i['timestamp'] for i in self.infos])
            tokens = [order[j] for j in frames_at_offsets(
                times, offsets, tolerance)[at] if j >= 0]
        if min_baseline <= 0 or not tokens:
            return tokens
        positions = self.poses[:, :3, 3]
        moved = np.linalg.norm(positions - positions[at], axis=1)
        out = []
        for token in tokens:
            j = order.index(token)
            if moved[j] < min_baseline and j != at:
                step = 1 if j > at else -1
                beyond = np.arange(j + step, len(order) if step > 0 else -1,
                                   step)
                far = beyond[moved[beyond] >= min_baseline]
                if len(far):
                    token = order[far[0]]
            if token not in out:
                out.append(token)
        return out


def dataset_scenes(dataset, skip: Sequence[str] = (),
                   only: Optional[Sequence[str]] = None
                   ) -> Iterator[SceneFrames]:
    """The scenes of a dataset in order of first appearance.

    Args:
        dataset: the dataset (see :class:`SceneFrames`).
        skip (Sequence[str]): scenes to leave out.
        only (Sequence[str], optional): if given, only these scenes.

    Yields:
        SceneFrames
    """
    skip = set(skip)
    only = None if only is None else set(only)
    scenes: Dict[str, List[int]] = {}
    for index, info in enumerate(dataset.data_list):
        scene = info['scene']
        if scene not in skip and (only is None or scene in only):
            scenes.setdefault(scene, []).append(index)
    for name, indices in scenes.items():
        yield SceneFrames(dataset, name, indices)
