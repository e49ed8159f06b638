"""The MC-NeRF's losses (pure functions, paper Eq. 10): a sigmoid focal
loss on the rendered class probabilities and the discriminative loss (De
Brabandere et al., 2017) on the rendered instance embeddings, per image."""
import torch

__all__ = ['rendered_focal_loss', 'discriminative_loss']


def _norm(vectors: torch.Tensor) -> torch.Tensor:
    """Euclidean norm over the last axis, with a finite gradient at 0."""
    return torch.sqrt((vectors * vectors).sum(-1) + 1e-12)


def rendered_focal_loss(probs: torch.Tensor, classes: torch.Tensor,
                        alpha: float = 0.25, gamma: float = 2.0,
                        eps: float = 1e-6) -> torch.Tensor:
    """Binary focal loss of each class's rendered probability.

    A labelled ray's target is 1 for its class and 0 for the others; a
    background ray's (class outside 0..C-1) is 0 for every class, so any
    density it meets where a class is likely costs.

    Args:
        probs (Tensor): (M, C) rendered probabilities in [0, 1].
        classes (Tensor): (M,) int64 ray classes (>= C: background).
        alpha (float): focal alpha (weight of the positives).
        gamma (float): focal gamma.
        eps (float): probabilities clamped to [eps, 1 - eps].

    Returns:
        Tensor: () the loss summed over rays and classes, divided by the
        number of labelled rays (at least 1).
    """
    num_classes = probs.shape[1]
    target = (classes[:, None] == torch.arange(
        num_classes, device=classes.device)[None]).to(probs.dtype)
    p = probs.clamp(eps, 1 - eps)
    p_t = p * target + (1 - p) * (1 - target)
    weight = alpha * target + (1 - alpha) * (1 - target)
    loss = -(weight * (1 - p_t).pow(gamma) * p_t.log()).sum()
    return loss / (classes < num_classes).sum().clamp_min(1)


def discriminative_loss(embeddings: torch.Tensor, instances: torch.Tensor,
                        images: torch.Tensor, delta_v: float = 0.5,
                        delta_d: float = 1.5, var_weight: float = 1.0,
                        dist_weight: float = 1.0,
                        reg_weight: float = 0.001) -> torch.Tensor:
    """The discriminative loss of rendered embeddings, per image.

    In each image, the embeddings of an instance's rays are pulled within
    ``delta_v`` of their mean (variance term), the means of its instances
    pushed ``2 * delta_d`` apart (distance term) and kept small
    (regulariser); each term is averaged over an image's instances (pairs)
    and the terms over images.

    Args:
        embeddings (Tensor): (M, E) rendered embeddings of labelled rays.
        instances (Tensor): (M,) int64 their instance ids.
        images (Tensor): (M,) int64 their image (e.g. frame x camera) ids.
        delta_v (float): pull margin.
        delta_d (float): push margin (means 2 delta_d apart).
        var_weight (float): weight of the variance term.
        dist_weight (float): weight of the distance term.
        reg_weight (float): weight of the regulariser.

    Returns:
        Tensor: () the loss (0 without rays).
    """
    if not len(embeddings):
        return embeddings.sum()
    pairs = torch.stack([images, instances], 1)
    keys, key_of_ray, counts = torch.unique(pairs, dim=0,
                                            return_inverse=True,
                                            return_counts=True)
    num_keys = len(keys)
    means = embeddings.new_zeros(num_keys, embeddings.shape[1]).index_add_(
        0, key_of_ray, embeddings) / counts[:, None]
    pull = (_norm(embeddings - means[key_of_ray]) -
            delta_v).clamp_min(0).pow(2)
    per_key = pull.new_zeros(num_keys).index_add_(0, key_of_ray,
                                                  pull) / counts
    image_of_key = torch.unique(keys[:, 0], return_inverse=True)[1]
    num_images = int(image_of_key.max()) + 1
    keys_per_image = torch.bincount(image_of_key, minlength=num_images)

    def per_image_mean(values):
        total = values.new_zeros(num_images).index_add_(0, image_of_key,
                                                        values)
        return total / keys_per_image

    variance = per_image_mean(per_key)
    regulariser = per_image_mean(_norm(means))
    same = image_of_key[:, None] == image_of_key[None]
    same &= ~torch.eye(num_keys, dtype=torch.bool, device=same.device)
    gaps = _norm(means[:, None] - means[None])
    push = torch.where(same, (2 * delta_d - gaps).clamp_min(0).pow(2),
                       torch.zeros_like(gaps))
    pair_count = (keys_per_image * (keys_per_image - 1)).clamp_min(1)
    distance = push.new_zeros(num_images).index_add_(
        0, image_of_key, push.sum(1)) / pair_count
    return (var_weight * variance + dist_weight * distance +
            reg_weight * regulariser).mean()
