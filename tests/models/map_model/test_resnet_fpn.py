"""ResNet: torchvision's keys and parameter counts, pretrained loading
through init_cfg, shapes, frozen stages; FPN: shapes and the top-down
path."""
import pytest
import torch

from projects.maprf.models.map_model import FPN, ResNet
from projects.maprf.registry import MODELS


@pytest.mark.parametrize('depth, count', [(18, 11_176_512),
                                          (50, 23_508_032)])
def test_torchvision_parameter_counts_without_fc(depth, count):
    # torchvision's resnet18 / resnet50 have 11,689,512 / 25,557,032
    # parameters; their fc layers 513,000 / 2,049,000
    model = ResNet(depth)
    assert sum(p.numel() for p in model.parameters()) == count


def test_torchvision_key_names():
    keys = set(ResNet(50).state_dict())
    for key in ('conv1.weight', 'bn1.running_mean', 'bn1.num_batches_tracked',
                'layer1.0.conv3.weight', 'layer1.0.downsample.0.weight',
                'layer1.0.downsample.1.running_var', 'layer4.2.bn3.bias'):
        assert key in keys
    assert not any(k.startswith('fc.') for k in keys)


def test_pretrained_weights_load_through_init_cfg(tmp_path):
    source = ResNet(18, base_channels=8)
    for param in source.parameters():
        torch.nn.init.normal_(param)
    state = dict(source.state_dict())
    state['fc.weight'] = torch.zeros(10, 64)  # as torchvision files have
    path = str(tmp_path / 'resnet.pth')
    torch.save(state, path)
    model = MODELS.build(dict(type='ResNet', depth=18, base_channels=8,
                              init_cfg=dict(type='Pretrained',
                                            checkpoint=path)))
    model.init_weights()
    for key, value in source.state_dict().items():
        torch.testing.assert_close(model.state_dict()[key], value)


def test_shapes_strides_and_frozen_stages():
    model = ResNet(18, base_channels=16, out_indices=(1, 2, 3),
                   frozen_stages=1, norm_eval=True)
    outs = model(torch.zeros(2, 3, 64, 96))
    assert [o.shape for o in outs] == [(2, 32, 8, 12), (2, 64, 4, 6),
                                       (2, 128, 2, 3)]
    assert model.out_channels == [16, 32, 64, 128]
    model.train()
    assert not any(p.requires_grad for p in model.layer1.parameters())
    assert all(p.requires_grad for p in model.layer2.parameters())
    assert not model.bn1.training and not model.layer3[0].bn1.training
    with pytest.raises(ValueError, match='depth'):
        ResNet(20)


def test_fpn_shapes_and_top_down_path():
    neck = FPN([32, 64], out_channels=24)
    fine = torch.zeros(1, 32, 8, 12)
    coarse = torch.randn(1, 64, 4, 6, requires_grad=True)
    outs = neck([fine, coarse])
    assert [o.shape for o in outs] == [(1, 24, 8, 12), (1, 24, 4, 6)]
    outs[0].sum().backward()  # the fine level sees the coarse one
    assert coarse.grad.abs().sum() > 0
    with pytest.raises(ValueError, match='2 levels'):
        neck([fine])
