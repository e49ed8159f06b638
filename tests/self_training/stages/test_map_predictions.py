"""The map model's predictions with instance features: each element
carries the last decoder layer's state of the query that decoded it."""
import os.path as osp

import numpy as np
import torch
from mmengine.config import Config

from projects.maprf.data_preparation.converters import load_rig
from projects.maprf.registry import MODELS
from projects.maprf.self_training.stages import predict_with_features
from projects.maprf.structures import MapSample

CONFIGS = osp.join(osp.dirname(__file__), '..', '..', '..', 'configs')


def test_features_are_the_decoding_queries_states():
    cfg = Config.fromfile(osp.join(CONFIGS, '_base_', 'models',
                                   'mapqr_tiny.py')).model
    cfg.bev_encoder.bev_size = (10, 20)
    cfg.head.num_queries = 8
    cfg.head.max_elements = 12
    torch.manual_seed(0)
    model = MODELS.build(cfg).eval()
    cams = load_rig('nuscenes', 0.04)
    width, height = (int(v) for v in cams.sizes[0])
    batch = dict(
        inputs=[torch.randint(0, 255, (len(cams), 3, height, width),
                              dtype=torch.uint8) for _ in range(2)],
        data_samples=[MapSample(f's/{i}', torch.tensor(cams.K).float(),
                                torch.tensor(cams.cam2ego).float(),
                                (height, width)) for i in range(2)])
    states = {}
    model.head.decoder.register_forward_hook(
        lambda module, args, out: states.update(last=out[0][-1]))
    with torch.no_grad():
        outputs = model(**model.data_preprocessor(batch), mode='tensor')
    predictions = predict_with_features(model, batch)
    assert [p.token for p in predictions] == ['s/0', 's/1']
    for b, prediction in enumerate(predictions):
        elements = prediction.elements
        assert prediction.instance_features.shape == (12, 64)
        # find each element's query by its feature alone, then check the
        # query's class score and points are the element's
        gaps = np.abs(prediction.instance_features[:, None] -
                      states['last'][b].numpy()[None]).sum(-1)
        query = gaps.argmin(1)
        assert np.allclose(gaps.min(1), 0.0)
        logits = outputs.logits[-1][b].sigmoid().numpy()
        np.testing.assert_allclose(elements.scores,
                                   logits[query, elements.labels],
                                   rtol=1e-6)
        np.testing.assert_allclose(
            elements.points, outputs.points[-1][b].numpy()[query],
            rtol=1e-6)
        assert len(set(query.tolist())) < 12  # some query in two classes
