"""Map-model predictions with instance features (the round's first stage).

The map head decodes (query, class) pairs into elements but does not
return the queries' features. Until it does, this adapter reads them: a
forward hook on ``head.decoder`` keeps the last decoder layer's instance
queries, the head decodes as usual (``head.predict``), and each decoded
element's query is found by its points (decoding copies a query's points
unchanged). What the head should add instead is described in
docs/self_training.md.
"""
from typing import Dict, List, Optional

import numpy as np
import torch
from mmengine.dataset import pseudo_collate
from torch.utils.data import DataLoader
from tqdm import tqdm

from ...structures import MapPrediction
from ...utils import ThreadGovernor, governed

__all__ = ['predict_with_features', 'predict_split']


def _query_of_elements(elements_points: np.ndarray,
                       query_points: np.ndarray) -> np.ndarray:
    """(N, P, D) decoded points, (Q, P, D) the queries' -> (N,) the query
    whose points each element carries."""
    gaps = np.abs(elements_points[:, None] - query_points[None]).sum((2, 3))
    return gaps.argmin(1)


@torch.no_grad()
def predict_with_features(model, batch: dict) -> List[MapPrediction]:
    """Predictions of a batch of frames, with each element's instance
    feature (the last decoder layer's query that made it).

    Args:
        model: a map model with ``data_preprocessor``, a ``head`` with a
            ``decoder`` returning ``(states, points)`` and ``predict``
            (e.g. :class:`MapQR`), in eval mode.
        batch (dict): collated ``inputs`` and ``data_samples``.

    Returns:
        list[MapPrediction]: one per frame, ``instance_features`` (N, C).
    """
    kept = {}

    def keep_states(module, args, output):
        kept['states'] = output[0][-1]

    handle = model.head.decoder.register_forward_hook(keep_states)
    try:
        data = model.data_preprocessor(batch, False)
        outputs = model(**data, mode='tensor')
    finally:
        handle.remove()
    tokens = [s.token for s in data['data_samples']]
    states = kept['states'].float().cpu().numpy()
    query_points = outputs.points[-1].detach().float().cpu().numpy()
    out = []
    for b, prediction in enumerate(model.head.predict(outputs, tokens)):
        query = _query_of_elements(prediction.elements.points,
                                   query_points[b])
        out.append(MapPrediction(prediction.token, prediction.elements,
                                 states[b][query]))
    return out


def predict_split(model, dataset, batch_size: int = 4,
                  progress: bool = True,
                  governor: Optional[ThreadGovernor] = None
                  ) -> Dict[str, MapPrediction]:
    """Predictions (with instance features) of every frame of a dataset.

    Args:
        model: the map model (see :func:`predict_with_features`); put in
            eval mode here.
        dataset: frames packed for the model (its pipeline ends in
            ``PackMapInputs``).
        batch_size (int): frames per forward pass.
        progress (bool): show a progress bar.
        governor (ThreadGovernor, optional): stepped before each batch.

    Returns:
        dict: token -> MapPrediction, in dataset order.
    """
    model.eval()
    loader = DataLoader(dataset, batch_size=batch_size, shuffle=False,
                        collate_fn=pseudo_collate)
    out = {}
    for batch in governed(tqdm(loader, desc='predict', unit='batch',
                               disable=not progress), governor):
        for prediction in predict_with_features(model, batch):
            out[prediction.token] = prediction
    return out
