"""MapQR: the map model (Liu et al., 2024): camera backbone and neck, a
BEV encoder, instance-query decoding into map elements, auxiliary
segmentation heads."""
from typing import Dict, List, Optional, Sequence

import torch
from mmengine.logging import MessageHub
from mmengine.model import BaseModel

from ...registry import MODELS
from ...structures import MapSample

__all__ = ['MapQR']


@MODELS.register_module()
class MapQR(BaseModel):
    """Multi-camera images to map elements (3D polylines, ego frame).

    Trained on whatever label set the dataset serves as ``labels3d`` (IPM
    weak labels, NeRF pseudo labels, or GT for the fully supervised upper
    bound); frames without label elements train the classifier towards
    background. A NaN or infinite prediction or loss stops training with
    an error naming the iteration and the frames.

    Args:
        backbone (dict): image backbone config (e.g. :class:`ResNet`).
        neck (dict): neck config (e.g. :class:`FPN`).
        bev_encoder (dict): BEV encoder config (e.g.
            :class:`BEVFormerEncoder`).
        head (dict): :class:`MapHead` config.
        bev_seg_head (dict, optional): :class:`BEVSegHead` config.
        pv_seg_head (dict, optional): :class:`PVSegHead` config (needs the
            2D labels: the dataset's ``load_labels2d``).
        feature_level (int): the neck level the encoder and PV head read.
        data_preprocessor (dict, optional): default
            :class:`MapDataPreprocessor`.
    """

    def __init__(self,
                 backbone: dict,
                 neck: dict,
                 bev_encoder: dict,
                 head: dict,
                 bev_seg_head: Optional[dict] = None,
                 pv_seg_head: Optional[dict] = None,
                 feature_level: int = 0,
                 data_preprocessor: Optional[dict] = None,
                 init_cfg: Optional[dict] = None):
        # built here, in this scope (mmengine's BaseModel would look in its
        # own registry)
        super().__init__(
            data_preprocessor=MODELS.build(
                data_preprocessor or dict(type='MapDataPreprocessor')),
            init_cfg=init_cfg)
        self.backbone = MODELS.build(backbone)
        self.neck = MODELS.build(neck)
        self.bev_encoder = MODELS.build(bev_encoder)
        self.head = MODELS.build(head)
        self.bev_seg_head = (MODELS.build(bev_seg_head)
                             if bev_seg_head else None)
        self.pv_seg_head = MODELS.build(pv_seg_head) if pv_seg_head else None
        self.feature_level = feature_level

    def extract_feats(self, images: torch.Tensor) -> torch.Tensor:
        """(B, N, 3, H, W) images -> (B, N, C, h, w) features."""
        batch, cams = images.shape[:2]
        feats = self.neck(self.backbone(images.flatten(0, 1)))
        feats = feats[self.feature_level]
        return feats.view(batch, cams, *feats.shape[1:])

    def forward(self, inputs: torch.Tensor,
                data_samples: Sequence[MapSample], mode: str = 'tensor'):
        """Args:
            inputs (Tensor): (B, N, 3, H, W) normalized images (padded at
                the bottom and right by the data preprocessor).
            data_samples (Sequence[MapSample]): the B frames.
            mode (str): 'loss' (dict of losses), 'predict' (list of
                MapPrediction) or 'tensor' (MapHeadOutputs).
        """
        if mode not in ('loss', 'predict', 'tensor'):
            raise ValueError(f'unknown mode {mode!r}')
        feats = self.extract_feats(inputs)
        device = inputs.device
        K = torch.stack([s.K for s in data_samples]).to(device)
        cam2ego = torch.stack([s.cam2ego for s in data_samples]).to(device)
        # the padded size: the features tile it exactly
        bev = self.bev_encoder(feats, K, cam2ego, inputs.shape[-2:])
        outputs = self.head(bev)
        tokens = [s.token for s in data_samples]
        if mode == 'tensor':
            return outputs
        if mode == 'predict':
            return self.head.predict(outputs, tokens)
        return self._losses(outputs, feats, bev, data_samples, tokens,
                            tuple(inputs.shape[-2:]))

    def _losses(self, outputs, feats, bev, data_samples, tokens,
                input_size) -> Dict[str, torch.Tensor]:
        labels3d = [s.labels3d for s in data_samples]
        if any(labels is None for labels in labels3d):
            raise ValueError('MapQR needs labels3d to train: name a label '
                             "set in the training dataset's label_file")
        _check_finite('the predicted points', outputs.points[-1], tokens)
        losses = self.head.loss(outputs, labels3d)
        if self.bev_seg_head is not None:
            losses.update(self.bev_seg_head.loss(self.bev_seg_head(bev),
                                                 labels3d))
        if self.pv_seg_head is not None:
            semantic = [s.semantic for s in data_samples]
            if any(s is None for s in semantic):
                raise ValueError('the PV segmentation head needs the 2D '
                                 'labels: set load_labels2d=True in the '
                                 'training dataset')
            losses.update(self.pv_seg_head.loss(
                self.pv_seg_head(feats),
                torch.stack(semantic).to(feats.device),
                data_samples[0].image_size, input_size))
        for name, value in losses.items():
            _check_finite(name, value, tokens)
        return losses


def _check_finite(name: str, value: torch.Tensor, tokens: List[str]):
    """Raises FloatingPointError if ``value`` has NaN or infinite
    entries, naming the training iteration and the frames."""
    if bool(torch.isfinite(value).all()):
        return
    iteration = MessageHub.get_current_instance().get_info('iter')
    where = '' if iteration is None else f' at iteration {iteration}'
    bad = 'NaN' if bool(torch.isnan(value).any()) else 'infinite'
    raise FloatingPointError(
        f'{name} is {bad}{where} (frames {tokens}); lower the learning '
        'rate or check the inputs and labels')
