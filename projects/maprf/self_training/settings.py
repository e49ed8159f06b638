"""The settings of a self-training round, typed: one home for every
default, built from a config's ``self_training`` section
(``configs/_base_/self_training/``), which states only what differs.

    self_training = dict(
        matcher=dict(type='MapToRayMatcher'),           # MATCHERS
        rays=dict(labelled=512, background=512),        # RaySettings
        nerf=dict(type='MCNeRF', ...),                  # MODELS
        nerf_train=dict(epochs=1.0, batch_frames=8,     # NeRFTrainSettings
                        optimizer=dict(lr=3e-3)),
        labeler=dict(type='NeRFLabeler', ...),          # LABEL_GENERATORS
        predict=dict(batch_size=4))                     # PredictSettings
"""
import copy
from dataclasses import asdict, dataclass, field, fields
from typing import Optional, Tuple

from mmengine.config import Config

from ..datasets.scene_frames import MIN_BASELINE

__all__ = ['NeRFTrainSettings', 'PredictSettings', 'RaySettings',
           'SelfTrainingSettings', 'plain_section', 'with_self_training']


def plain_section(section) -> dict:
    """A config section (``ConfigDict``) as plain, JSON-ready data ({} for
    None)."""
    return Config(dict(section=section)).to_dict()['section'] \
        if section else {}


def _merged(default: dict, override: Optional[dict]) -> dict:
    """``default`` with ``override``'s keys, nested dicts merged key by key
    (a ``type`` other than the default's replaces the whole dict)."""
    if not override:
        return copy.deepcopy(default)
    if override.get('type', default.get('type')) != default.get('type'):
        return copy.deepcopy(dict(override))
    out = copy.deepcopy(default)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _build(cls, section: Optional[dict], where: str):
    """``cls`` from a config dict, naming an unknown key and its section."""
    section = dict(section or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(section) - known)
    if unknown:
        raise ValueError(f'self_training.{where}: unknown settings {unknown}'
                         f'; known: {sorted(known)}')
    return cls(**section)


@dataclass(frozen=True)
class RaySettings:
    """What the MC-NeRF trains on, per frame (the ``rays`` stage).

    Args:
        aux_offsets (tuple): the auxiliary frames' time offsets from the
            frame, seconds (paper: +-2 s).
        labelled (int): labelled rays drawn per frame (its own and its
            auxiliary frames' pixels together).
        background (int): rays of unlabelled pixels per frame.
        tolerance (float): the most an auxiliary frame's time may differ
            from the offset's, seconds.
        min_baseline (float): where the ego stood still, auxiliary frames
            at least this far away instead, metres
            (:meth:`SceneFrames.neighbours`).
        seed (int): the drawing seed.
    """
    aux_offsets: Tuple[float, ...] = (-2.0, 2.0)
    labelled: int = 1024
    background: int = 1024
    tolerance: float = 0.25
    min_baseline: float = MIN_BASELINE
    seed: int = 0

    def __post_init__(self):
        object.__setattr__(self, 'aux_offsets',
                           tuple(float(o) for o in self.aux_offsets))

    def to_dict(self) -> dict:
        """JSON-ready (the stage's settings record)."""
        return dict(asdict(self), aux_offsets=list(self.aux_offsets))


def _default_optimizer() -> dict:
    return dict(type='AdamW', lr=4.5e-4, weight_decay=0.01)


def _default_scheduler() -> dict:
    return dict(type='CosineAnnealingLR', eta_min_ratio=0.01)


@dataclass(frozen=True)
class NeRFTrainSettings:
    """How the MC-NeRF is trained over the split (the ``nerf`` stage,
    :func:`train_nerf`).

    Args:
        epochs (float): passes over the frames (a fraction allowed).
        batch_frames (int): frames per step (paper: 24).
        rays_per_frame (int, optional): rays drawn per frame and step
            (None: the frame's whole pool).
        background (bool): train on the background rays too.
        seed (int): the field's initialisation, shuffling and drawing seed.
        optimizer (dict): an mmengine optimizer config (``OPTIMIZERS``),
            merged into the default, AdamW 4.5e-4 with weight decay 0.01
            (paper, Sec. IV-A).
        scheduler (dict): an mmengine parameter scheduler
            (``PARAM_SCHEDULERS``) stepped once per step over the whole
            training (``begin=0``, ``end`` the steps, ``by_epoch=False``),
            merged into the default cosine decay to 1 % of the peak.
    """
    epochs: float = 1.0
    batch_frames: int = 8
    rays_per_frame: Optional[int] = None
    background: bool = True
    seed: int = 0
    optimizer: dict = field(default_factory=_default_optimizer)
    scheduler: dict = field(default_factory=_default_scheduler)

    @classmethod
    def from_dict(cls, section: Optional[dict]) -> 'NeRFTrainSettings':
        """From a config's ``nerf_train`` (optimizer and scheduler merged
        into the defaults)."""
        section = dict(section or {})
        for name, default in (('optimizer', _default_optimizer()),
                              ('scheduler', _default_scheduler())):
            section[name] = _merged(default, section.get(name))
        return _build(cls, section, 'nerf_train')

    def to_dict(self) -> dict:
        """JSON-ready (the stage's settings record)."""
        return asdict(self)


@dataclass(frozen=True)
class PredictSettings:
    """The map model's predictions of the training split.

    Args:
        batch_size (int): frames per forward pass.
    """
    batch_size: int = 4


@dataclass(frozen=True)
class SelfTrainingSettings:
    """A round's components and settings.

    Args:
        matcher (dict): the matcher's config (``MATCHERS``).
        labeler (dict): the pseudo labeler's config (``LABEL_GENERATORS``).
        nerf (dict, optional): the MC-NeRF's config (``MODELS``); needed
            by a labeler that reads a field (``needs_nerf``).
        rays (RaySettings): the field's training rays.
        nerf_train (NeRFTrainSettings): the field's training.
        predict (PredictSettings): the map model's predictions.
    """
    matcher: dict
    labeler: dict
    nerf: Optional[dict] = None
    rays: RaySettings = field(default_factory=RaySettings)
    nerf_train: NeRFTrainSettings = field(default_factory=NeRFTrainSettings)
    predict: PredictSettings = field(default_factory=PredictSettings)

    @classmethod
    def from_config(cls, section) -> 'SelfTrainingSettings':
        """From a config's ``self_training`` section (a ``ConfigDict`` or
        dict).

        Raises:
            ValueError: no section, a component missing or an unknown
                setting (naming it).
        """
        if not section:
            raise ValueError('the config has no self_training section '
                             '(configs/_base_/self_training/)')
        section = plain_section(section)
        for name in ('matcher', 'labeler'):
            if not section.get(name):
                raise ValueError(f'self_training.{name} is not set')
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(section) - known)
        if unknown:
            raise ValueError(f'self_training: unknown sections {unknown}; '
                             f'known: {sorted(known)}')
        return cls(
            matcher=section['matcher'], labeler=section['labeler'],
            nerf=section.get('nerf'),
            rays=_build(RaySettings, section.get('rays'), 'rays'),
            nerf_train=NeRFTrainSettings.from_dict(section.get('nerf_train')),
            predict=_build(PredictSettings, section.get('predict'),
                           'predict'))


def with_self_training(cfg: Config, section_file: str) -> Config:
    """``cfg`` given the ``self_training`` section of ``section_file``
    where it has none of its own (in place; e.g. a map model's config run
    as a round by a tool).

    Returns:
        Config: ``cfg``.
    """
    if 'self_training' not in cfg:
        section = Config.fromfile(section_file).self_training
        cfg.merge_from_dict(dict(self_training=section.to_dict()))
    return cfg
