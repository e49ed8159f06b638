"""Height-kernel attention reads the features where its pillar points
project, in the cameras that see them, and nothing elsewhere."""
import torch
from torch import nn

from projects.maprf.geometry import project_points
from projects.maprf.models.map_model import HeightKernelAttention

H, W = 32, 64
K = torch.tensor([[20.0, 0, 31.5], [0, 20.0, 15.5], [0, 0, 1]])
# camera z (optical axis) along ego x, camera x along -y, camera y along -z
FORWARD = torch.tensor([[0.0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 1.5],
                        [0, 0, 0, 1]])
BACKWARD = torch.diag(torch.tensor([-1.0, -1, 1, 1])) @ FORWARD


def _features(cam_ids):
    """(1, N, 4, H, W): column, row, 1, camera id."""
    rows, cols = torch.meshgrid(torch.arange(H).float(),
                                torch.arange(W).float(), indexing='ij')
    return torch.stack([
        torch.stack([cols, rows, torch.ones_like(cols),
                     torch.full_like(cols, i)]) for i in cam_ids
    ])[None]


def _identity_attention(**kwargs):
    attention = HeightKernelAttention(
        embed_dims=4, num_heads=1, heights=(0.0, ), kernel_size=(1, 1),
        height_refine=False, dropout=0.0, **kwargs)
    for linear in (attention.value_proj, attention.output_proj):
        nn.init.eye_(linear.weight)
        nn.init.zeros_(linear.bias)
    return attention


def test_queries_read_the_feature_at_their_projection():
    attention = _identity_attention(num_cams=1)
    bev_xy = torch.tensor([[8.0, 1.0], [12.0, -2.0], [-8.0, 0.0]])
    out = attention(torch.zeros(1, 3, 4), bev_xy, _features([0]),
                    K[None, None], FORWARD[None, None], (H, W))
    points = torch.cat([bev_xy, torch.zeros(3, 1)], -1)
    uv, _ = project_points(points, K, FORWARD)
    assert torch.allclose(out[0, :2, :2], uv[:2], atol=1e-4)
    assert torch.allclose(out[0, :2, 2], torch.ones(2))
    # behind the camera: nothing seen, nothing read
    assert torch.count_nonzero(out[0, 2]) == 0


def test_each_query_reads_the_camera_that_sees_it():
    attention = _identity_attention(num_cams=1)
    bev_xy = torch.tensor([[8.0, 1.0], [-8.0, 1.0]])
    cams = torch.stack([FORWARD, BACKWARD])[None]
    out = attention(torch.zeros(1, 2, 4), bev_xy, _features([0, 1]),
                    K.expand(1, 2, 3, 3), cams, (H, W))
    assert torch.allclose(out[0, :, 3], torch.tensor([0.0, 1.0]))
    assert torch.allclose(out[0, :, 2], torch.ones(2))


def test_features_at_a_coarser_stride_are_read_at_scaled_cells():
    attention = _identity_attention(num_cams=1)
    bev_xy = torch.tensor([[8.0, 1.0]])
    feats = _features([0])[..., ::2, ::2]  # stride 2: cells (2c, 2r) values
    out = attention(torch.zeros(1, 1, 4), bev_xy, feats, K[None, None],
                    FORWARD[None, None], (H, W))
    uv, _ = project_points(torch.tensor([[8.0, 1.0, 0.0]]), K, FORWARD)
    cell = (uv + 0.5) / 2 - 0.5
    # feature cell c holds image column 2c
    assert torch.allclose(out[0, 0, :2], 2 * cell[0], atol=1e-4)


def test_learned_heights_move_the_pillar_and_train():
    attention = HeightKernelAttention(embed_dims=8, num_heads=2,
                                      heights=(-1.0, 0.0), kernel_size=(2, 2))
    with torch.no_grad():
        attention.height_offsets.bias.fill_(0.5)
    points = attention.pillar_points(torch.zeros(1, 3, 8),
                                     torch.zeros(3, 2))
    assert torch.allclose(points[0, 0, :, 2], torch.tensor([-0.5, 0.5]))
    query = torch.randn(1, 3, 8)
    out = attention(query, torch.tensor([[8.0, 1.0], [10, 0], [6, -1]]),
                    torch.randn(1, 1, 8, H, W), K[None, None],
                    FORWARD[None, None], (H, W))
    out.sum().backward()
    assert attention.height_offsets.weight.grad.abs().sum() > 0


def test_a_query_two_cameras_see_averages_them_in_its_own_frame():
    attention = _identity_attention(num_cams=2)
    bev_xy = torch.tensor([[8.0, 1.0], [-8.0, 1.0]])
    # frame 0: both cameras look forward; frame 1: one forward, one back
    cams = torch.stack([torch.stack([FORWARD, FORWARD]),
                        torch.stack([FORWARD, BACKWARD])])
    feats = _features([0, 1]).expand(2, -1, -1, -1, -1).clone()
    feats[1, :, 2] = 2.0  # channel 2 tells the frames apart
    out = attention(torch.zeros(2, 2, 4), bev_xy, feats,
                    K.expand(2, 2, 3, 3), cams, (H, W))
    uv, _ = project_points(torch.tensor([[8.0, 1.0, 0.0]]), K, FORWARD)
    # frame 0, query ahead: the mean of cameras 0 and 1, at its projection
    assert torch.allclose(out[0, 0, :2], uv[0], atol=1e-4)
    assert torch.allclose(out[0, 0, 2:], torch.tensor([1.0, 0.5]))
    # frame 0, query behind: no camera sees it
    assert torch.count_nonzero(out[0, 1]) == 0
    # frame 1: each query read by its one camera, in frame 1's features
    assert torch.allclose(out[1, :, 2:], torch.tensor([[2.0, 0.0],
                                                       [2.0, 1.0]]))


def test_chunks_of_queries_give_the_same_features_and_gradients():
    torch.manual_seed(0)
    whole = HeightKernelAttention(embed_dims=8, num_heads=2, num_cams=2,
                                  heights=(-1.0, 0.0), dropout=0.0)
    chunked = HeightKernelAttention(embed_dims=8, num_heads=2, num_cams=2,
                                    heights=(-1.0, 0.0), dropout=0.0,
                                    chunk_size=3)
    for p in whole.parameters():
        nn.init.normal_(p, std=0.3)
    chunked.load_state_dict(whole.state_dict())
    bev_xy = torch.rand(8, 2) * 8 + torch.tensor([4.0, -4.0])
    # two cameras ahead, 20 degrees apart: most queries in both
    yaw = torch.eye(4)
    yaw[:2, :2] = torch.tensor([[0.94, -0.34], [0.34, 0.94]])
    cams = torch.stack([FORWARD, yaw @ FORWARD])[None].expand(2, -1, -1, -1)
    feats = torch.randn(2, 2, 8, H, W)
    outs = []
    for attention in (whole, chunked):
        query = torch.randn(2, 8, 8, requires_grad=True,
                            generator=torch.Generator().manual_seed(1))
        out = attention(query, bev_xy, feats, K.expand(2, 2, 3, 3), cams,
                        (H, W))
        out.square().sum().backward()
        outs.append((out, query.grad, attention.height_offsets.weight.grad))
    for a, b in zip(*outs):
        assert torch.allclose(a, b, atol=1e-5)
