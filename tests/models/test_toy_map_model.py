import torch

from projects.maprf.datasets import ToyMapDataset
from projects.maprf.models import ToyMapModel
from projects.maprf.structures import MapPrediction


def test_loss_and_predict(tmp_path):
    data = ToyMapDataset(str(tmp_path), 'train', num_frames=4)
    batch = [data[i] for i in range(4)]
    inputs = [b['inputs'] for b in batch]
    samples = dict(
        token=[b['data_samples']['token'] for b in batch],
        labels3d=[b['data_samples']['labels3d'] for b in batch])
    model = ToyMapModel()
    losses = model(inputs, samples, mode='loss')
    assert set(losses) == {'loss_points', 'loss_confidence'}
    sum(losses.values()).backward()
    assert model.mlp[0].weight.grad is not None
    with torch.no_grad():
        preds = model(inputs, samples, mode='predict')
    assert isinstance(preds[0], MapPrediction)
    assert preds[0].elements.points.shape == (3, 20, 3)
    assert ((preds[0].elements.scores > 0) &
            (preds[0].elements.scores <= 1)).all()
