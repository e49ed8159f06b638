"""Top-k decoding over (query, class) pairs."""
import numpy as np
import torch

from projects.maprf.models.map_model import decode_topk


def test_topk_over_query_class_pairs():
    logits = torch.tensor([[3.0, -5.0, 1.0], [-5.0, 2.0, -5.0],
                           [-1.0, -5.0, -5.0]])
    points = torch.arange(3 * 4 * 3, dtype=torch.float32).view(3, 4, 3)
    elements = decode_topk(logits, points, max_elements=4)
    assert elements.labels.tolist() == [0, 1, 2, 0]
    np.testing.assert_allclose(elements.scores,
                               torch.sigmoid(torch.tensor([3.0, 2, 1, -1])))
    np.testing.assert_array_equal(elements.points[0], points[0].numpy())
    np.testing.assert_array_equal(elements.points[2], points[0].numpy())
    np.testing.assert_array_equal(elements.points[3], points[2].numpy())
    assert len(decode_topk(logits, points, max_elements=100)) == 9
