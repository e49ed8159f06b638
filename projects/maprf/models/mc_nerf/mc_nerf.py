"""MCNeRF: the Map-Conditioned NeRF (paper, Sec. III-B): density,
semantics and instance embeddings of samples near the neural points of a
frame's map predictions, volume-rendered along labelled rays."""
from typing import Dict, Optional, Sequence

import torch
from mmengine.model import BaseModule

from ...geometry import pixel_rays
from ...registry import MODELS
from ...structures import MAP_CLASSES, MapPrediction, RayRenderings
from .map_field import MapField
from .nerf_losses import discriminative_loss, rendered_focal_loss
from .neural_points import NeuralPoints, make_neural_points
from .point_aggregation import (aggregate_neighbours,
                                polyline_square_distances)
from .ray_sampler import RaySamples, sample_near_points
from .renderers import ray_argmax_depth, render_values, render_weights

__all__ = ['MCNeRF']


@MODELS.register_module()
class MCNeRF(BaseModule):
    """One field for every frame of a split (generalisable: it is
    conditioned on each frame's neural points, not fitted per scene).

    A ray of frame b is sampled every ``step`` metres up to ``far``,
    keeping only samples within ``radius`` of a neural point of frame b
    (:func:`sample_near_points`; elsewhere the density is zero); each kept
    sample aggregates its ``num_neighbours`` nearest neural points (F3,
    inverse squared distance weights, F4) and predicts density, semantic
    logits and an instance embedding (F5..F7, :class:`MapField`), which
    are volume-rendered.

    Density prior (``prior_width`` w, not in the paper): F5's output is
    lowered by ``d^2 / (2 w^2)``, d the sample's distance to the nearest
    neural polyline (:func:`polyline_square_distances`), so an untrained
    field's densest sample on a ray is where the ray passes closest to the
    conditioning map, and the training moves the polylines (F1) and
    reshapes the density (F5) from there. Without it (``None``) the
    density is flat at initialisation and the labels alone must localise
    it along each ray (docs/self_training.md has both measured).

    Semantics render as class probabilities ``sum_j w_j sigmoid(s_j)``
    (there is no colour: a ray through empty space renders no class).

    Args:
        instance_dims (int): C of the map model's instance features.
        num_points (int): P, points per predicted element.
        num_classes (int): classes.
        feature_dims (int): point and sample feature channels.
        hidden_dims (int): hidden channels of the MLPs.
        embed_dims (int): instance embedding channels.
        encoding (dict, optional): :class:`FrequencyEncoding` arguments.
        density_shift (float): density = softplus(F5 - shift).
        prior_width (float, optional): w of the density prior, metres
            (None: no prior).
        max_offset (float): the largest move F1 gives a neural point along
            each axis, metres.
        num_neighbours (int): K.
        radius (float): the neighbourhood of a neural point, metres.
        near (float): first sample depth, metres.
        far (float): last sample depth, metres.
        step (float): sample spacing, metres.
        max_candidates (int): neural points considered per ray.
        semantic_weight (float): weight of the focal loss.
        instance_weight (float): weight of the discriminative loss.
        focal (dict, optional): ``alpha`` and ``gamma`` of the focal loss.
        discriminative (dict, optional): :func:`discriminative_loss`
            margins and weights (default ``delta_v=0.5, delta_d=1.5``).
        chunk_rays (int): rays rendered at once without gradients.
        init_cfg (dict, optional): mmengine initialisation.
    """

    def __init__(self,
                 instance_dims: int = 256,
                 num_points: int = 20,
                 num_classes: int = len(MAP_CLASSES),
                 feature_dims: int = 64,
                 hidden_dims: int = 64,
                 embed_dims: int = 8,
                 encoding: Optional[dict] = None,
                 density_shift: float = 1.0,
                 prior_width: Optional[float] = None,
                 max_offset: float = 1.0,
                 num_neighbours: int = 8,
                 radius: float = 2.0,
                 near: float = 0.3,
                 far: float = 35.0,
                 step: float = 0.3,
                 max_candidates: int = 64,
                 semantic_weight: float = 1.0,
                 instance_weight: float = 1.0,
                 focal: Optional[dict] = None,
                 discriminative: Optional[dict] = None,
                 chunk_rays: int = 8192,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        self.field = MapField(instance_dims, num_points, feature_dims,
                              hidden_dims, num_classes, embed_dims,
                              encoding, density_shift, max_offset)
        if prior_width is not None and prior_width <= 0:
            raise ValueError(f'prior_width must be > 0 or None, got '
                             f'{prior_width}')
        self.prior_width = prior_width
        self.num_classes = num_classes
        self.num_neighbours = num_neighbours
        self.radius = radius
        self.near = near
        self.far = far
        self.step = step
        self.max_candidates = max_candidates
        self.semantic_weight = semantic_weight
        self.instance_weight = instance_weight
        self.focal = dict(alpha=0.25, gamma=2.0, **(focal or {}))
        self.discriminative = dict(delta_v=0.5, delta_d=1.5,
                                   **(discriminative or {}))
        self.chunk_rays = chunk_rays

    @property
    def device(self) -> torch.device:
        return next(self.parameters()).device

    def neural_points(self,
                      predictions: Sequence[MapPrediction]) -> NeuralPoints:
        """Neural points of B frames' kept predictions (Eq. 3; see
        :func:`make_neural_points`)."""
        return make_neural_points(self.field, predictions, self.device)

    def _sample(self, origins, directions, frames, points) -> RaySamples:
        """The rays' samples near neural points (see :meth:`render`)."""
        return sample_near_points(
            origins, directions, frames, points.positions, points.frames,
            points.num_frames, self.near, self.far, self.step, self.radius,
            self.num_neighbours, self.max_candidates)

    def _field_at(self, samples: RaySamples, points: NeuralPoints):
        """The field's density (S,), semantic logits and embeddings at the
        samples."""
        field = self.field
        features = field.sample_features(
            aggregate_neighbours(field, samples, points), samples.positions)
        offset = None
        if self.prior_width is not None:
            offset = -polyline_square_distances(samples, points) / (
                2 * self.prior_width**2)
        return field.heads(features, offset)

    def _evaluate(self, origins, directions, frames, points):
        """The samples of the rays and the field's density, semantic logits
        and embeddings at them (see :meth:`render`)."""
        samples = self._sample(origins, directions, frames, points)
        return (samples, *self._field_at(samples, points))

    def render(self, origins: torch.Tensor, directions: torch.Tensor,
               frames: torch.Tensor,
               points: NeuralPoints) -> RayRenderings:
        """Renders rays of the batch's frames.

        Args:
            origins (Tensor): (M, 3) ray origins, each in its frame's ego
                frame, metres.
            directions (Tensor): (M, 3) unit directions.
            frames (Tensor): (M,) int64 each ray's frame in ``points``.
            points (NeuralPoints): the frames' neural points.

        Returns:
            RayRenderings (attached to the graph)
        """
        samples, density, logits, embeddings = self._evaluate(
            origins, directions, frames, points)
        weights, opacity = render_weights(density, samples.rays,
                                          samples.num_rays, self.step)
        max_density, density_depth = ray_argmax_depth(
            density, samples.depths, samples.rays, samples.num_rays)
        _, weight_depth = ray_argmax_depth(weights, samples.depths,
                                           samples.rays, samples.num_rays)
        return RayRenderings(
            render_values(weights, logits.sigmoid(), samples.rays,
                          samples.num_rays),
            render_values(weights, embeddings, samples.rays,
                          samples.num_rays), opacity, max_density,
            density_depth, weight_depth,
            torch.bincount(samples.rays, minlength=samples.num_rays))

    @torch.no_grad()
    def render_chunked(self, origins: torch.Tensor, directions: torch.Tensor,
                       frames: torch.Tensor,
                       points: NeuralPoints) -> RayRenderings:
        """:meth:`render` without gradients, ``chunk_rays`` rays at a time
        (same arguments), detached on the CPU."""
        return RayRenderings.concatenate([
            self.render(origins[s:s + self.chunk_rays],
                        directions[s:s + self.chunk_rays],
                        frames[s:s + self.chunk_rays], points).detach()
            for s in range(0, max(len(origins), 1), self.chunk_rays)
        ])

    @torch.no_grad()
    def densest_in_groups(self, origins: torch.Tensor,
                          directions: torch.Tensor, frames: torch.Tensor,
                          points: NeuralPoints, ray_groups: torch.Tensor,
                          point_groups: torch.Tensor):
        """Per ray the largest density, and its depth, among the samples
        whose nearest neural point is of the ray's group (e.g. the ray's
        2D instance and the predictions matched to it; a ray of group -1
        takes every sample, as :meth:`render` does), ``chunk_rays`` rays
        at a time, without gradients.

        Args:
            origins (Tensor): (M, 3) ray origins, each in its frame's ego
                frame, metres.
            directions (Tensor): (M, 3) unit directions.
            frames (Tensor): (M,) int64 each ray's frame in ``points``.
            points (NeuralPoints): the frames' neural points.
            ray_groups (Tensor): (M,) int64 each ray's group, -1: none.
            point_groups (Tensor): (Np,) int64 each neural point's group
                (>= 0).

        Returns:
            tuple: ``max_density`` (M,) 1/m and ``depth`` (M,) metres, on
            the CPU; both 0 for a ray with no sample of its group.
        """
        densities, depths = [], []
        for s in range(0, len(origins), self.chunk_rays):
            sl = slice(s, s + self.chunk_rays)
            samples = self._sample(origins[sl], directions[sl], frames[sl],
                                   points)
            if len(samples):  # the field only at samples of the ray's group
                group = ray_groups[sl][samples.rays]
                samples = samples.select((group < 0) | (
                    point_groups[samples.neighbours[:, 0]] == group))
            if not len(samples):  # no ray near a neural point of its group
                densities.append(torch.zeros(samples.num_rays))
                depths.append(torch.zeros(samples.num_rays))
                continue
            density = self._field_at(samples, points)[0]
            best, depth = ray_argmax_depth(density, samples.depths,
                                           samples.rays, samples.num_rays)
            densities.append(best.cpu())
            depths.append(depth.cpu())
        if not densities:
            return torch.zeros(0), torch.zeros(0)
        return torch.cat(densities), torch.cat(depths)

    def render_camera(self, K: torch.Tensor, cam2ego: torch.Tensor,
                      height: int, width: int,
                      points: NeuralPoints) -> RayRenderings:
        """Every pixel of one camera of frame 0 of ``points``, without
        gradients (e.g. to draw the rendered semantics).

        Args:
            K (Tensor): (3, 3) intrinsics of the image to render, pixels.
            cam2ego (Tensor): (4, 4) camera to ego transform.
            height (int): H, pixels.
            width (int): W, pixels.
            points (NeuralPoints): the frame's neural points.

        Returns:
            RayRenderings: H x W rays, row-major.
        """
        origins, directions = pixel_rays(K.double(), cam2ego.double(),
                                         height, width)
        origins = origins.reshape(-1, 3).float().to(self.device)
        directions = directions.reshape(-1, 3).float().to(self.device)
        return self.render_chunked(
            origins, directions,
            torch.zeros(len(origins), dtype=torch.long, device=self.device),
            points)

    def loss(self, renderings: RayRenderings, classes: torch.Tensor,
             instances: torch.Tensor,
             images: torch.Tensor) -> Dict[str, torch.Tensor]:
        """The weighted losses of rendered rays.

        Args:
            renderings (RayRenderings): of M rays.
            classes (Tensor): (M,) int64 class of each ray's pixel (>=
                num_classes: background).
            instances (Tensor): (M,) int64 instance ids (ignored for
                background rays).
            images (Tensor): (M,) int64 the image of each ray (the
                discriminative loss is per image).

        Returns:
            dict: ``loss_semantic`` and ``loss_instance``.
        """
        labelled = classes < self.num_classes
        return dict(
            loss_semantic=self.semantic_weight * rendered_focal_loss(
                renderings.semantics, classes, **self.focal),
            loss_instance=self.instance_weight * discriminative_loss(
                renderings.embeddings[labelled], instances[labelled],
                images[labelled], **self.discriminative))
