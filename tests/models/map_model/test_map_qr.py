"""MapQR end to end on a small rig: losses and gradients, predictions,
empty frames, clear errors for missing labels and NaNs; the paper
configs build and run a forward and backward pass."""
import os.path as osp

import numpy as np
import pytest
import torch
from mmengine.config import Config
from mmengine.logging import MessageHub

from projects.maprf.data_preparation.converters import load_rig
from projects.maprf.registry import MODELS
from projects.maprf.structures import MapElements, MapPrediction, MapSample

CONFIGS = osp.join(osp.dirname(__file__), '..', '..', '..', 'configs')


def _tiny_model(**head):
    cfg = Config.fromfile(osp.join(CONFIGS, '_base_', 'models',
                                   'mapqr_tiny.py')).model
    cfg.bev_encoder.bev_size = (10, 20)
    cfg.head.num_queries = 8
    cfg.head.update(head)
    torch.manual_seed(0)
    return MODELS.build(cfg)


def _batch(rig='nuscenes', scale=0.04, labels=True, semantic=False):
    cams = load_rig(rig, scale)
    width, height = (int(v) for v in cams.sizes[0])
    line = np.stack([np.linspace(2, 25, 20), np.full(20, 3.0),
                     np.full(20, -1.5)], -1)
    elements = [MapElements([0], line[None]), MapElements.empty(20)]
    samples = [
        MapSample(token=f's/{i}', K=torch.tensor(cams.K).float(),
                  cam2ego=torch.tensor(cams.cam2ego).float(),
                  image_size=(height, width),
                  labels3d=elements[i] if labels else None,
                  semantic=torch.full((len(cams), height, width), 255,
                                      dtype=torch.uint8)
                  if semantic else None) for i in range(2)
    ]
    images = [torch.randint(0, 255, (len(cams), 3, height, width),
                            dtype=torch.uint8) for _ in range(2)]
    return dict(inputs=images, data_samples=samples)


def test_losses_backward_and_predictions():
    model = _tiny_model()
    data = model.data_preprocessor(_batch(), True)
    assert data['inputs'].shape[:3] == (2, 6, 3)
    losses = model(**data, mode='loss')
    assert {'loss_cls', 'loss_pts', 'loss_dir', 'loss_bev_seg'} <= set(
        losses)
    sum(losses.values()).backward()
    grads = [p.grad for p in model.backbone.parameters()]
    assert any(g is not None and g.abs().sum() > 0 for g in grads)
    model.eval()
    with torch.no_grad():
        preds = model(**model.data_preprocessor(_batch(), False),
                      mode='predict')
    assert [p.token for p in preds] == ['s/0', 's/1']
    assert isinstance(preds[0], MapPrediction)
    assert preds[0].elements.points.shape[1:] == (20, 3)


def test_training_needs_a_label_set():
    model = _tiny_model()
    data = model.data_preprocessor(_batch(labels=False), True)
    with pytest.raises(ValueError, match='label_file'):
        model(**data, mode='loss')


def test_the_pv_head_needs_2d_labels_and_trains_with_them():
    model = _tiny_model()
    model.pv_seg_head = MODELS.build(dict(type='PVSegHead', in_channels=64))
    with pytest.raises(ValueError, match='load_labels2d'):
        model(**model.data_preprocessor(_batch(), True), mode='loss')
    losses = model(**model.data_preprocessor(_batch(semantic=True), True),
                   mode='loss')
    assert torch.isfinite(losses['loss_pv_seg'])


def test_nan_is_reported_with_the_iteration_and_frames():
    model = _tiny_model()
    with torch.no_grad():
        model.head.reference[0].weight.fill_(float('nan'))
    MessageHub.get_current_instance().update_info('iter', 41)
    with pytest.raises(FloatingPointError, match=r'iteration 41.*s/0'):
        model(**model.data_preprocessor(_batch(), True), mode='loss')


def test_frames_must_share_their_camera_stack():
    model = _tiny_model()
    batch = _batch()
    batch['inputs'][1] = batch['inputs'][1][:5]
    with pytest.raises(ValueError, match='same cameras'):
        model.data_preprocessor(batch, True)


def test_the_paper_config_runs_forward_and_backward():
    """The full-size model (ResNet-50, 3 encoder layers on 100 x 200 BEV,
    6 decoder layers, 100 queries) builds; on one Argoverse-2 frame (7
    cameras) of small images it runs with a 50 x 100 BEV grid (the grid
    sampling of 20000 BEV queries alone is a minute on 2 cores)."""
    cfg = Config.fromfile(osp.join(CONFIGS, 'mapqr',
                                   'mapqr_r50_av2_3d_6e_gt.py')).model
    cfg.backbone.init_cfg = None  # no pretrained file in tests
    model = MODELS.build(cfg)
    assert model.bev_encoder.bev_size == (100, 200)
    assert len(model.bev_encoder.layers) == 3
    assert len(model.head.decoder.layers) == 6
    assert model.head.queries.num_embeddings == 100
    cfg.bev_encoder.bev_size = (50, 100)
    model = MODELS.build(cfg)
    batch = _batch('av2', scale=0.03, semantic=True)
    batch = dict(inputs=batch['inputs'][:1],
                 data_samples=batch['data_samples'][:1])
    losses = model(**model.data_preprocessor(batch, True), mode='loss')
    assert {'loss_pv_seg', 'loss_bev_seg', 'd4.loss_pts'} <= set(losses)
    sum(losses.values()).backward()
    grad = model.bev_encoder.layers[0].cross_attn.weights.weight.grad
    assert grad is not None and torch.isfinite(grad).all()


def test_the_nuscenes_config_builds_with_its_range():
    cfg = Config.fromfile(osp.join(CONFIGS, 'mapqr',
                                   'mapqr_r50_nuscenes_3d_24e_gt.py')).model
    cfg.backbone.init_cfg = None
    model = MODELS.build(cfg)
    assert model.head.pc_range == (-30.0, -15.0, -2.0, 30.0, 15.0, 2.0)
    assert model.head.assigner.pc_range == model.head.pc_range
    heights = model.bev_encoder.layers[0].cross_attn.heights
    assert len(heights) == 8 and heights.abs().max() < 2
