"""MapHead: instance queries decoded into map elements, with a
classification and a regression branch per decoder layer."""
import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import torch
from mmengine.model import BaseModule
from torch import nn

from ...registry import MODELS, TASK_UTILS
from ...structures import MapElements, MapPrediction
from .decoding import decode_topk
from .losses import direction_cosine_loss, points_l1_loss, sigmoid_focal_loss

__all__ = ['MapHead', 'MapHeadOutputs']


@dataclass
class MapHeadOutputs:
    """What the head predicts, for every decoder layer.

    Attributes:
        logits (list[Tensor]): L x (B, Q, C) class logits.
        points (list[Tensor]): L x (B, Q, P, D) points, ego frame, metres.
    """

    logits: List[torch.Tensor]
    points: List[torch.Tensor]


def _cls_branch(embed_dims, num_classes):
    branch = nn.Sequential(
        nn.Linear(embed_dims, embed_dims), nn.LayerNorm(embed_dims),
        nn.ReLU(inplace=True), nn.Linear(embed_dims, embed_dims),
        nn.LayerNorm(embed_dims), nn.ReLU(inplace=True),
        nn.Linear(embed_dims, num_classes))
    nn.init.constant_(branch[-1].bias, -math.log((1 - 0.01) / 0.01))
    return branch


def _reg_branch(embed_dims, hidden_dims, outputs):
    return nn.Sequential(
        nn.Linear(embed_dims, hidden_dims), nn.ReLU(inplace=True),
        nn.Linear(hidden_dims, hidden_dims), nn.ReLU(inplace=True),
        nn.Linear(hidden_dims, hidden_dims), nn.ReLU(inplace=True),
        nn.Linear(hidden_dims, outputs))


@MODELS.register_module()
class MapHead(BaseModule):
    """Map element queries (MapQR): one content and one positional query
    per instance; initial points from the positional query; a decoder
    that refines them layer by layer; per-layer branches.

    Losses (each decoder layer, its own Hungarian assignment): sigmoid
    focal classification, normalized points L1 summed over the points and
    coordinates of an element, direction cosine summed over its segments;
    each divided by the matched elements of the batch. The last layer's
    losses are ``loss_cls``, ``loss_pts``, ``loss_dir``; earlier layers'
    ``d<l>.loss_*``.

    Args:
        num_classes (int): classes C.
        embed_dims (int): channels.
        num_queries (int): instance queries Q.
        num_points (int): points P per element.
        num_dims (int): point coordinates D, 2 (BEV) or 3.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        decoder (dict): an :class:`InstancePointDecoder` config.
        assigner (dict): a :class:`MapHungarianAssigner` config.
        reg_dims (int): hidden channels of the regression branches.
        loss_weights (dict): weights of ``cls``, ``pts`` and ``dir``.
        focal (dict): focal ``alpha`` and ``gamma`` of the class loss.
        max_elements (int): elements decoded per frame.
    """

    def __init__(self,
                 num_classes: int = 3,
                 embed_dims: int = 256,
                 num_queries: int = 100,
                 num_points: int = 20,
                 num_dims: int = 3,
                 pc_range: Sequence[float] = (-30.0, -15.0, -5.0, 30.0, 15.0,
                                              3.0),
                 decoder: Optional[dict] = None,
                 assigner: Optional[dict] = None,
                 reg_dims: int = 512,
                 loss_weights: Optional[Dict[str, float]] = None,
                 focal: Optional[Dict[str, float]] = None,
                 max_elements: int = 50,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        if num_dims not in (2, 3):
            raise ValueError(f'num_dims must be 2 or 3, got {num_dims}')
        self.num_classes, self.num_points = num_classes, num_points
        self.num_dims, self.max_elements = num_dims, max_elements
        self.pc_range = tuple(float(v) for v in pc_range)
        self.loss_weights = dict(cls=2.0, pts=5.0, dir=0.005)
        self.loss_weights.update(loss_weights or {})
        self.focal = dict(alpha=0.25, gamma=2.0)
        self.focal.update(focal or {})
        self.decoder = MODELS.build(dict(
            dict(type='InstancePointDecoder', embed_dims=embed_dims,
                 num_points=num_points), **(decoder or {})))
        self.assigner = TASK_UTILS.build(dict(
            dict(type='MapHungarianAssigner', pc_range=self.pc_range),
            **(assigner or {})))
        self.queries = nn.Embedding(num_queries, 2 * embed_dims)
        self.reference = nn.Sequential(
            nn.Linear(embed_dims, embed_dims), nn.ReLU(inplace=True),
            nn.Linear(embed_dims, num_points * num_dims))
        layers = self.decoder.num_layers
        self.cls_branches = nn.ModuleList(
            _cls_branch(embed_dims, num_classes) for _ in range(layers))
        self.reg_branches = nn.ModuleList(
            _reg_branch(embed_dims, reg_dims, num_points * num_dims)
            for _ in range(layers))
        low = torch.tensor(self.pc_range[:num_dims])
        high = torch.tensor(self.pc_range[3:3 + num_dims])
        self.register_buffer('low', low, persistent=False)
        self.register_buffer('span', high - low, persistent=False)

    def forward(self, bev: torch.Tensor) -> MapHeadOutputs:
        """Args:
            bev (Tensor): (B, C, H, W) BEV features.

        Returns:
            MapHeadOutputs
        """
        batch = bev.shape[0]
        pos, query = self.queries.weight.expand(batch, -1, -1).chunk(2, -1)
        reference = self.reference(pos).sigmoid().view(
            batch, -1, self.num_points, self.num_dims)
        states, points = self.decoder(query, pos, reference, bev,
                                      self.reg_branches)
        return MapHeadOutputs(
            logits=[cls(s) for cls, s in zip(self.cls_branches, states)],
            points=[self.low + p * self.span for p in points])

    def _targets(self, labels3d: Sequence[MapElements], device):
        targets = []
        for elements in labels3d:
            if elements.points.shape[-1] < self.num_dims:
                raise ValueError(
                    f'labels3d have {elements.points.shape[-1]} '
                    f'coordinates; the head predicts {self.num_dims}')
            if elements.num_points != self.num_points:
                raise ValueError(
                    f'labels3d have {elements.num_points} points per '
                    f'element; the head predicts {self.num_points}')
            points = torch.as_tensor(
                elements.points[..., :self.num_dims], dtype=torch.float32,
                device=device)
            points = torch.minimum(torch.maximum(points, self.low),
                                   self.low + self.span)
            labels = torch.as_tensor(elements.labels, device=device)
            targets.append((labels, points))
        return targets

    def _layer_loss(self, logits, points, targets):
        labels, matched, goals = [], [], []
        for frame_logits, frame_points, (gt_labels, gt_points) in zip(
                logits, points, targets):
            result = self.assigner.assign(frame_logits, frame_points,
                                          gt_labels, gt_points)
            frame_labels = gt_labels.new_full((len(frame_logits), ),
                                              self.num_classes)
            frame_labels[result.pred_index] = gt_labels[result.gt_index]
            labels.append(frame_labels)
            matched.append(frame_points[result.pred_index])
            goals.append(result.gt_points)
        labels = torch.cat(labels)
        matched, goals = torch.cat(matched), torch.cat(goals)
        num_pos = max(float(len(matched)), 1.0)
        loss_cls = sigmoid_focal_loss(logits.flatten(0, 1), labels,
                                      avg_factor=num_pos, **self.focal)
        # the pure losses average over elements (and points, segments)
        loss_pts = points_l1_loss(matched, goals,
                                  self.pc_range) * self.num_points
        loss_dir = direction_cosine_loss(matched, goals) * (
            self.num_points - 1)
        weights = self.loss_weights
        return dict(loss_cls=weights['cls'] * loss_cls,
                    loss_pts=weights['pts'] * loss_pts,
                    loss_dir=weights['dir'] * loss_dir)

    def loss(self, outputs: MapHeadOutputs,
             labels3d: Sequence[MapElements]) -> Dict[str, torch.Tensor]:
        """The losses of every decoder layer.

        Args:
            outputs (MapHeadOutputs): the head's outputs for B frames.
            labels3d (Sequence[MapElements]): B frames' label elements, ego
                frame, metres (may be empty).

        Returns:
            dict[str, Tensor]: the weighted losses.
        """
        targets = self._targets(labels3d, outputs.logits[0].device)
        losses = {}
        last = len(outputs.logits) - 1
        for layer, (logits, points) in enumerate(
                zip(outputs.logits, outputs.points)):
            prefix = '' if layer == last else f'd{layer}.'
            for name, value in self._layer_loss(logits, points,
                                                targets).items():
                losses[prefix + name] = value
        return losses

    def predict(self, outputs: MapHeadOutputs,
                tokens: Sequence[str]) -> List[MapPrediction]:
        """Top-k decoding of the last layer.

        Args:
            outputs (MapHeadOutputs): the head's outputs for B frames.
            tokens (Sequence[str]): the B frames' tokens.

        Returns:
            list[MapPrediction]
        """
        return [
            MapPrediction(token, decode_topk(logits, points,
                                             self.max_elements))
            for token, logits, points in zip(
                tokens, outputs.logits[-1], outputs.points[-1])
        ]
