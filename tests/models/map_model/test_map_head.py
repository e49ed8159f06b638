"""MapHead: outputs in metres inside the range, per-layer losses, empty
frames, bad labels, top-k predictions."""
import numpy as np
import pytest
import torch

from projects.maprf.models.map_model import MapHead
from projects.maprf.structures import MapElements, MapPrediction

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def _head(**kwargs):
    torch.manual_seed(0)
    return MapHead(embed_dims=16, num_queries=6, num_points=4,
                   pc_range=PC_RANGE, reg_dims=32, max_elements=5,
                   decoder=dict(num_layers=2, num_heads=4, ffn_dims=32,
                                dropout=0.0), **kwargs)


def _labels():
    line = np.stack([np.linspace(-10, 10, 4), np.full(4, 2.0),
                     np.full(4, -1.0)], -1)
    return [MapElements([0, 2], np.stack([line, line + [0, 3, 0]])),
            MapElements.empty(4)]


def test_outputs_are_metres_inside_the_range():
    out = _head()(torch.randn(2, 16, 5, 10))
    assert len(out.logits) == len(out.points) == 2
    assert out.logits[-1].shape == (2, 6, 3)
    points = out.points[-1]
    assert points.shape == (2, 6, 4, 3)
    low, high = torch.tensor(PC_RANGE[:3]), torch.tensor(PC_RANGE[3:])
    assert ((points >= low) & (points <= high)).all()


def test_losses_of_every_layer_and_empty_frames():
    head = _head()
    out = head(torch.randn(2, 16, 5, 10))
    losses = head.loss(out, _labels())
    assert set(losses) == {'loss_cls', 'loss_pts', 'loss_dir',
                           'd0.loss_cls', 'd0.loss_pts', 'd0.loss_dir'}
    assert all(torch.isfinite(v) for v in losses.values())
    sum(losses.values()).backward()
    # a batch of empty frames trains the classifier only
    out = head(torch.randn(2, 16, 5, 10))
    losses = head.loss(out, [MapElements.empty(4)] * 2)
    assert losses['loss_pts'] == 0 and losses['loss_cls'] > 0


def test_the_point_loss_falls_when_the_points_fit():
    head = _head()
    bev = torch.randn(1, 16, 5, 10)
    labels = _labels()[:1]
    optimizer = torch.optim.Adam(head.parameters(), 1e-2)
    first = None
    for _ in range(30):
        loss = head.loss(head(bev), labels)['loss_pts']
        first = float(loss.detach()) if first is None else first
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert float(loss.detach()) < 0.3 * first


def test_bad_labels_are_refused():
    head = _head()
    out = head(torch.randn(1, 16, 5, 10))
    with pytest.raises(ValueError, match='points per element'):
        head.loss(out, [MapElements([0], np.zeros((1, 20, 3)))])
    with pytest.raises(ValueError, match='coordinates'):
        head.loss(out, [MapElements([0], np.zeros((1, 4, 2)))])


def test_predictions_are_top_k_map_elements():
    head = _head()
    preds = head.predict(head(torch.randn(2, 16, 5, 10)), ['a/0', 'a/1'])
    assert [p.token for p in preds] == ['a/0', 'a/1']
    assert isinstance(preds[0], MapPrediction)
    elements = preds[0].elements
    assert elements.points.shape == (5, 4, 3)
    assert (np.diff(elements.scores) <= 0).all()
