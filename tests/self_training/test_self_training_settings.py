"""The typed settings of a round: defaults in one place, a config's
section merged into them, unknown settings named."""
import pytest
from mmengine.config import Config

from projects.maprf.self_training import (NeRFTrainSettings, RaySettings,
                                          SelfTrainingSettings)

_COMPONENTS = dict(matcher=dict(type='MapToRayMatcher'),
                   labeler=dict(type='PredictionLabeler'))


def test_a_section_states_only_what_differs():
    settings = SelfTrainingSettings.from_config(Config(dict(
        self_training=dict(_COMPONENTS, rays=dict(labelled=64),
                           nerf_train=dict(optimizer=dict(lr=1e-3))))
    ).self_training)
    assert settings.rays == RaySettings(labelled=64)
    assert settings.rays.aux_offsets == (-2.0, 2.0)
    train = settings.nerf_train
    assert train.optimizer == dict(type='AdamW', lr=1e-3, weight_decay=0.01)
    assert train.scheduler == NeRFTrainSettings().scheduler
    assert settings.predict.batch_size == 4


def test_another_optimizer_type_replaces_the_default():
    train = NeRFTrainSettings.from_dict(dict(optimizer=dict(
        type='SGD', lr=0.1)))
    assert train.optimizer == dict(type='SGD', lr=0.1)


@pytest.mark.parametrize('section, message', [
    (dict(rays=dict(labeled=64)), r"self_training.rays: unknown settings "
     r"\['labeled'\]"),
    (dict(nerf_train=dict(lr=1e-3)), r"nerf_train: unknown settings "
     r"\['lr'\]"),
    (dict(nerf_training=dict()), r"unknown sections \['nerf_training'\]"),
])
def test_an_unknown_setting_is_named(section, message):
    with pytest.raises(ValueError, match=message):
        SelfTrainingSettings.from_config(dict(_COMPONENTS, **section))


def test_a_missing_component_or_section_is_named():
    with pytest.raises(ValueError, match='self_training.labeler is not set'):
        SelfTrainingSettings.from_config(dict(matcher=dict(type='M')))
    with pytest.raises(ValueError, match='no self_training section'):
        SelfTrainingSettings.from_config(None)


def test_records_are_json_ready():
    assert RaySettings(aux_offsets=[-1, 1]).to_dict()['aux_offsets'] == [
        -1.0, 1.0]
