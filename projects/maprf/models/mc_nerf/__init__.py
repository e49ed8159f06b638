"""The Map-Conditioned NeRF and its parts: neural points, the field's
sub-MLPs F1..F7, the ray sampler with empty-space skipping, aggregation,
volume rendering and losses."""
from .frequency_encoding import FrequencyEncoding
from .map_field import MapField, mlp
from .mc_nerf import MCNeRF
from .nerf_losses import discriminative_loss, rendered_focal_loss
from .neural_points import NeuralPoints, make_neural_points
from .point_aggregation import (aggregate_neighbours, idw_weights,
                                polyline_square_distances)
from .ray_sampler import RaySamples, sample_near_points
from .renderers import ray_argmax_depth, render_values, render_weights

__all__ = [
    'FrequencyEncoding', 'MapField', 'MCNeRF', 'NeuralPoints',
    'RaySamples', 'aggregate_neighbours', 'discriminative_loss',
    'idw_weights', 'make_neural_points', 'mlp',
    'polyline_square_distances', 'ray_argmax_depth', 'render_values',
    'render_weights', 'rendered_focal_loss', 'sample_near_points'
]
