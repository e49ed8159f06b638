"""RayRenderings: what a radiance field renders along a batch of rays (the
MC-NeRF's output, the input of its losses and of the pseudo labels)."""
from dataclasses import dataclass, fields

import torch

__all__ = ['RayRenderings']


@dataclass
class RayRenderings:
    """Volume-rendered outputs of M rays, ray by ray.

    Attributes:
        semantics (Tensor): (M, C) rendered class probabilities,
            ``sum_j w_j sigmoid(s_j)``, in [0, opacity]: a ray through
            empty space renders 0 for every class.
        embeddings (Tensor): (M, E) rendered instance embeddings,
            ``sum_j w_j e_j``.
        opacity (Tensor): (M,) ``sum_j w_j`` in [0, 1].
        max_density (Tensor): (M,) the largest density on the ray, 1/m (0
            where no sample was evaluated).
        max_density_depth (Tensor): (M,) distance along the ray of that
            sample, metres (0 where none).
        max_weight_depth (Tensor): (M,) distance of the sample with the
            largest weight ``w_j``, metres (0 where none).
        num_samples (Tensor): (M,) int64 samples evaluated on the ray
            (those near a neural point; 0: the ray is empty space).
    """

    semantics: torch.Tensor
    embeddings: torch.Tensor
    opacity: torch.Tensor
    max_density: torch.Tensor
    max_density_depth: torch.Tensor
    max_weight_depth: torch.Tensor
    num_samples: torch.Tensor

    def __post_init__(self):
        sizes = {len(getattr(self, f.name)) for f in fields(self)}
        if len(sizes) != 1:
            raise ValueError(f'RayRenderings fields differ in length: '
                             f'{sorted(sizes)}')

    def __len__(self) -> int:
        return len(self.opacity)

    @property
    def hit(self) -> torch.Tensor:
        """(M,) bool: rays with at least one evaluated sample."""
        return self.num_samples > 0

    def detach(self) -> 'RayRenderings':
        """The same renderings, detached from the graph, on the CPU."""
        return RayRenderings(*(getattr(self, f.name).detach().cpu()
                               for f in fields(self)))

    @classmethod
    def concatenate(cls, parts) -> 'RayRenderings':
        """The renderings of several ray batches one after the other."""
        return cls(*(torch.cat([getattr(p, f.name) for p in parts])
                     for f in fields(cls)))
