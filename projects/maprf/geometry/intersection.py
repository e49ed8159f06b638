"""Ray intersections with planes and oriented boxes."""
import torch

__all__ = ['intersect_rays_plane', 'intersect_rays_boxes']

#: |n . d| at or below which a ray counts as parallel to a plane.
_PARALLEL = 1e-9


def intersect_rays_plane(origins: torch.Tensor, directions: torch.Tensor,
                         normal: torch.Tensor, offset: torch.Tensor):
    """Intersections of rays with planes ``n . x = offset``.

    Args:
        origins (Tensor): (..., 3) ray origins, metres, any frame.
        directions (Tensor): (..., 3) ray directions (unit vectors for ``t``
            in metres), same frame.
        normal (Tensor): (..., 3) plane normals (any length; ``offset``
            scales with it), same frame.
        offset (Tensor): (...) plane offsets, ``n . x`` on the plane; all
            four broadcast together.

    Returns:
        tuple: ``t`` (...) distance from the origin along the direction (in
        units of the direction's length), inf where there is no hit; and
        ``hit`` (...) bool, True where ``t > 0`` and the ray is not
        parallel to the plane (``|n . d| > 1e-9``).
    """
    offset = torch.as_tensor(offset, dtype=origins.dtype,
                             device=origins.device)
    denom = (normal * directions).sum(-1)
    parallel = denom.abs() <= _PARALLEL
    t = (offset - (normal * origins).sum(-1)) / torch.where(
        parallel, torch.ones_like(denom), denom)
    hit = ~parallel & (t > 0)
    return torch.where(hit, t, torch.full_like(t, float('inf'))), hit


def intersect_rays_boxes(origins: torch.Tensor, directions: torch.Tensor,
                         boxes: torch.Tensor):
    """Nearest entry of rays into yawed 3D boxes (slab method).

    A ray whose origin lies inside a box hits it at ``t = 0``.

    Args:
        origins (Tensor): (N, 3) ray origins, metres, any frame.
        directions (Tensor): (N, 3) ray directions (unit vectors for ``t``
            in metres), same frame.
        boxes (Tensor): (K, 7) boxes in the same frame: centre x, y, z,
            length (along the box's x axis), width (y), height (z), metres,
            and yaw (rotation about z, from the frame's x axis to the box's,
            radians).

    Returns:
        tuple: ``t`` (N,) distance to the nearest box entry at or after the
        origin (in units of the direction's length), inf where no box is
        hit; and ``index`` (N,) int64, the index of that box, -1 where none.
    """
    num = origins.shape[0]
    if boxes.shape[0] == 0:
        return (origins.new_full((num, ), float('inf')),
                torch.full((num, ), -1, dtype=torch.int64,
                           device=origins.device))
    cos, sin = torch.cos(boxes[:, 6]), torch.sin(boxes[:, 6])
    rel = origins[:, None] - boxes[None, :, :3]

    def to_box(vec):
        """(N, K, 3) vectors in the frame -> in each box's axes."""
        return torch.stack([
            cos * vec[..., 0] + sin * vec[..., 1],
            cos * vec[..., 1] - sin * vec[..., 0], vec[..., 2]
        ], -1)

    local_o = to_box(rel)
    local_d = to_box(directions[:, None].expand_as(rel))
    half = boxes[None, :, 3:6] / 2
    parallel = local_d.abs() <= _PARALLEL
    safe_d = torch.where(parallel, torch.ones_like(local_d), local_d)
    t_a, t_b = (-half - local_o) / safe_d, (half - local_o) / safe_d
    inf = torch.full_like(t_a, float('inf'))
    inside = local_o.abs() <= half
    t_near = torch.where(parallel, torch.where(inside, -inf, inf),
                         torch.minimum(t_a, t_b)).amax(-1)
    t_far = torch.where(parallel, torch.where(inside, inf, -inf),
                        torch.maximum(t_a, t_b)).amin(-1)
    hit = (t_near <= t_far) & (t_far >= 0)
    t_hit = torch.where(hit, t_near.clamp_min(0), inf[..., 0])
    t, index = t_hit.min(-1)
    return t, torch.where(torch.isfinite(t), index, torch.full_like(index,
                                                                    -1))
