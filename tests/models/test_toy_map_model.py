"""ToyMapModel: one slot per class, its points read from the frame's
description (it learns them: held-out frames end up far nearer their
elements than the training set's mean shapes), the loss pairs slots with
classes whatever the labels' order, and predictions are the tensor
outputs with score = exp(-predicted error)."""
import numpy as np
import pytest
import torch

from projects.maprf.datasets import ToyMapDataset
from projects.maprf.models import ToyMapModel
from projects.maprf.structures import MapElements, MapPrediction


def _batch(dataset, indices=None):
    items = [dataset[i] for i in (indices or range(len(dataset)))]
    return [b['inputs'] for b in items], dict(
        token=[b['data_samples']['token'] for b in items],
        labels3d=[b['data_samples']['labels3d'] for b in items])


@pytest.fixture
def one_thread():
    """A tiny MLP: one thread (two spin on a busy 2-core machine), torch's
    count restored afterwards."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_loss_and_predict(tmp_path):
    data = ToyMapDataset(str(tmp_path), 'train', num_frames=4)
    inputs, samples = _batch(data)
    torch.manual_seed(0)
    model = ToyMapModel()
    losses = model(inputs, samples, mode='loss')
    assert set(losses) == {'loss_points', 'loss_confidence'}
    sum(losses.values()).backward()
    assert model.mlp[0].weight.grad.abs().sum() > 0
    with torch.no_grad():
        points, log_error = model(inputs, samples, mode='tensor')
        preds = model(inputs, samples, mode='predict')
    assert points.shape == (4, 3, 20, 3) and log_error.shape == (4, 3)
    # each frame's description gives its own elements
    assert (points[1:] - points[0]).abs().amax(dim=(1, 2, 3)).min() > 1e-3
    assert [p.token for p in preds] == samples['token']
    for i, pred in enumerate(preds):
        assert isinstance(pred, MapPrediction)
        assert pred.elements.labels.tolist() == [0, 1, 2]  # slot = class
        np.testing.assert_allclose(pred.elements.points, points[i].numpy(),
                                   rtol=1e-6)
        np.testing.assert_allclose(pred.elements.scores,
                                   np.exp(-np.exp(log_error[i].numpy())),
                                   rtol=1e-5)


def test_the_loss_pairs_slots_with_classes(tmp_path):
    """The labels' order does not matter (slot c learns class c); which
    points carry which label does."""
    data = ToyMapDataset(str(tmp_path), 'train', num_frames=4)
    inputs, samples = _batch(data)
    torch.manual_seed(0)
    model = ToyMapModel()
    with torch.no_grad():
        losses = model(inputs, samples, mode='loss')
        order = np.array([2, 0, 1])
        shuffled = [MapElements(e.labels[order], e.points[order])
                    for e in samples['labels3d']]
        same = model(inputs, dict(samples, labels3d=shuffled), mode='loss')
        swapped = [MapElements(e.labels, e.points[order])
                   for e in samples['labels3d']]
        wrong = model(inputs, dict(samples, labels3d=swapped), mode='loss')
    for name in losses:
        torch.testing.assert_close(same[name], losses[name])
    assert not torch.isclose(wrong['loss_points'], losses['loss_points'])


def test_learns_the_elements_from_the_descriptions(tmp_path, one_thread):
    """50 full-batch AdamW steps on 64 frames: on 32 held-out frames the
    points' L1 error (metres) is under half that of the training frames'
    mean shape per class (which any model ignoring its inputs could at
    best approach), and both losses fell. Measured with seeds 0 to 2:
    0.88 to 0.91 m against 3.24 m (untrained: 6.7 m)."""
    train = ToyMapDataset(str(tmp_path), 'train', num_frames=64)
    val = ToyMapDataset(str(tmp_path), 'val', num_frames=32)
    x_train, s_train = _batch(train)
    x_val, s_val = _batch(val)
    mean_shape = np.mean([e.points for e in s_train['labels3d']], axis=0)
    mean_shape_error = np.mean([np.abs(e.points - mean_shape).mean()
                                for e in s_val['labels3d']])
    torch.manual_seed(0)
    model = ToyMapModel()
    optimizer = torch.optim.AdamW(model.parameters(), lr=3e-3)
    with torch.no_grad():
        first = model(x_train, s_train, mode='loss')
    for _ in range(50):
        loss = sum(model(x_train, s_train, mode='loss').values())
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        last = model(x_train, s_train, mode='loss')
        held_out = model(x_val, s_val, mode='loss')
    assert held_out['loss_points'] < 0.5 * mean_shape_error, (
        float(held_out['loss_points']), mean_shape_error)
    for name in first:
        assert last[name] < 0.5 * first[name], name
