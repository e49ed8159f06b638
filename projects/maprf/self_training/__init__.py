"""MapRF's self-training (paper, Algorithm 1): the typed settings of a
round, its stages, one round outside the runner, its report and picture,
and the hook that runs every round inside one mmengine Runner."""
from .round_outputs import load_round
from .round_pictures import draw_round_sample
from .round_schedule import RoundSchedule
from .self_training_hook import SelfTrainingHook
from .self_training_report import load_report, val_scores, write_report
from .self_training_round import SelfTrainingRound
from .settings import (NeRFTrainSettings, PredictSettings, RaySettings,
                       SelfTrainingSettings, plain_section, with_self_training)

__all__ = [
    'NeRFTrainSettings', 'PredictSettings', 'RaySettings', 'RoundSchedule',
    'SelfTrainingHook', 'SelfTrainingRound', 'SelfTrainingSettings',
    'draw_round_sample', 'load_report',
    'load_round', 'plain_section', 'val_scores', 'with_self_training',
    'write_report'
]
