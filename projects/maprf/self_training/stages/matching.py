"""Matching every frame of a split (the round's second stage), and the
matches file (JSON)."""
from typing import Dict, Optional

from tqdm import tqdm

from ...datasets import dataset_scenes
from ...structures import (AuxiliaryViews, InstanceMatches, LabelledRays,
                           MapElements, MapPrediction)
from ...utils import dump_json_atomic, read_json, share_items
from ..settings import RaySettings

__all__ = ['match_split', 'dump_matches', 'load_matches']


def _views(scene, info: dict, aux_frames: RaySettings) -> AuxiliaryViews:
    """A frame's auxiliary views, its frames from the scene's one lookup
    (:meth:`SceneFrames.neighbours`).

    Args:
        scene (SceneFrames): the frame's scene.
        info (dict): the frame's info.
        aux_frames (RaySettings): ``aux_offsets`` (s), ``tolerance`` (s)
            and ``min_baseline`` (m) of the lookup.

    Returns:
        AuxiliaryViews: the auxiliary frames' rays and poses.
    """
    tokens = scene.neighbours(info, aux_frames.min_baseline,
                              aux_frames.aux_offsets, aux_frames.tolerance)
    return AuxiliaryViews.from_samples(scene.sample(info['token']),
                                       [scene.sample(t) for t in tokens])


def match_split(matcher, dataset, predictions: Dict[str, MapPrediction],
                labels: Optional[Dict[str, MapElements]] = None,
                progress: bool = True,
                aux_frames: Optional[RaySettings] = None,
                workers: int = 1) -> Dict[str, InstanceMatches]:
    """The matches of every frame of a dataset.

    Args:
        matcher (BaseMatcher): the matcher.
        dataset: frames with 2D labels (see :class:`SceneFrames`).
        predictions (dict): token -> the frame's MapPrediction.
        labels (dict, optional): token -> the frame's elements in the
            previous round's label set (for matchers that need them;
            frames without an entry have none).
        progress (bool): show a progress bar (of this process's share).
        aux_frames (RaySettings, optional): where a matcher that measures
            its predictions in the auxiliary frames (``needs_views``)
            finds them: ``aux_offsets``, ``tolerance`` and
            ``min_baseline`` (None: the defaults); unused by the others.
        workers (int): processes that share the scenes (at most one a
            scene; :func:`share_items`, the matches come back as JSON).

    Returns:
        dict: token -> InstanceMatches, in dataset order.

    Raises:
        ValueError: a frame without predictions, or a matcher that needs
            labels without them.
    """
    if matcher.needs_labels and labels is None:
        raise ValueError(f'{type(matcher).__name__} needs the previous '
                         "round's label set: the training dataset names no "
                         'label_file')
    scenes = list(dict.fromkeys(info['scene'] for info in dataset.data_list))

    def share(mine: list, k: int) -> list:
        """(token, matches as JSON) of the scenes ``mine`` (share
        ``k``)."""
        mine = set(mine)
        frames = sum(info['scene'] in mine for info in dataset.data_list)
        out = []
        with tqdm(total=frames, desc='match', unit='frame',
                  disable=not progress or k != 0) as bar:
            for scene in dataset_scenes(dataset, only=mine):
                for info in scene.infos:
                    out.append((info['token'], _match(
                        matcher, scene, info, predictions, labels,
                        aux_frames).to_json()))
                    bar.update(1)
        return out

    out = {token: InstanceMatches.from_json(frame, f'match share {k}')
           for k, frames in enumerate(share_items(share, scenes, workers))
           for token, frame in frames}
    return {info['token']: out[info['token']] for info in dataset.data_list}


def _match(matcher, scene, info: dict,
           predictions: Dict[str, MapPrediction],
           labels: Optional[Dict[str, MapElements]],
           aux_frames: Optional[RaySettings]) -> InstanceMatches:
    """One frame's matches (see :func:`match_split`)."""
    token = info['token']
    if token not in predictions:
        raise ValueError(f'{token}: no predictions')
    frame_labels = None
    if labels is not None:
        frame_labels = labels.get(token, MapElements.empty())
    views = _views(scene, info, aux_frames or RaySettings()) \
        if matcher.needs_views else None
    return matcher.match(predictions[token],
                         LabelledRays.from_sample(scene.sample(token)),
                         frame_labels, views)


def dump_matches(path: str, matches: Dict[str, InstanceMatches],
                 meta: Optional[dict] = None) -> None:
    """Writes matches as JSON, atomically."""
    dump_json_atomic(dict(meta=dict(meta or {}),
                          frames=[m.to_json() for m in matches.values()]),
                     path)


def load_matches(path: str) -> Dict[str, InstanceMatches]:
    """Reads matches written by :func:`dump_matches`.

    Raises:
        ValueError: a malformed file (naming it and the frame).
    """
    raw = read_json(path, 'matches file')
    if not isinstance(raw, dict) or not isinstance(raw.get('frames'), list):
        raise ValueError(f"{path}: missing key 'frames' (a list)")
    out = {}
    for frame in raw['frames']:
        matches = InstanceMatches.from_json(frame, path)
        out[matches.token] = matches
    return out
