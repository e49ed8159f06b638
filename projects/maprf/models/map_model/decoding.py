"""NMS-free decoding of a map model's outputs into map elements (MapTR's
top-k over query-class pairs)."""
import torch

from ...structures import MapElements

__all__ = ['decode_topk']


def decode_topk(logits: torch.Tensor, points: torch.Tensor,
                max_elements: int = 50) -> MapElements:
    """The ``max_elements`` most confident (query, class) pairs of one
    frame as map elements; a query can appear under several classes.

    Args:
        logits (Tensor): (Q, C) class logits.
        points (Tensor): (Q, P, D) points of each query, ego frame, metres.
        max_elements (int): elements kept, at most Q x C.

    Returns:
        MapElements: (N, P, D) with sigmoid scores, most confident first.
    """
    num_classes = logits.shape[1]
    scores = logits.detach().sigmoid().flatten()
    top = min(max_elements, scores.numel())
    values, index = scores.topk(top)
    query = torch.div(index, num_classes, rounding_mode='floor')
    labels = index % num_classes
    return MapElements(labels.cpu().numpy(),
                       points.detach()[query].float().cpu().numpy(),
                       values.float().cpu().numpy())
