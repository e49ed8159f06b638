"""RoundSchedule: how a training run's epochs split into self-training
rounds, and the checks that the run's loop fits them."""
from dataclasses import dataclass
from typing import List, Optional

__all__ = ['RoundSchedule']


@dataclass(frozen=True)
class RoundSchedule:
    """Round 0's epochs, then ``rounds`` rounds of ``round_epochs`` each.

    Args:
        rounds (int): self-training rounds after round 0 (paper: 3).
        first_epochs (int): round 0's epochs (on the config's label set).
        round_epochs (int, optional): each later round's epochs (default
            ``first_epochs``).
    """
    rounds: int = 3
    first_epochs: int = 1
    round_epochs: Optional[int] = None

    def __post_init__(self):
        if (self.rounds < 0 or self.first_epochs < 1
                or (self.round_epochs or 1) < 1):
            raise ValueError(
                f'self-training needs rounds >= 0 and epochs >= 1, got '
                f'rounds={self.rounds}, first_epochs={self.first_epochs}, '
                f'round_epochs={self.round_epochs}')
        if self.round_epochs is None:
            object.__setattr__(self, 'round_epochs', self.first_epochs)

    @property
    def total_epochs(self) -> int:
        """The run's epochs (``train_cfg.max_epochs``)."""
        return self.last_epoch(self.rounds)

    def round_of(self, epoch: int) -> int:
        """The round that trains epoch ``epoch`` (0-based)."""
        if epoch < self.first_epochs:
            return 0
        return 1 + (epoch - self.first_epochs) // self.round_epochs

    def last_epoch(self, r: int) -> int:
        """The number of epochs done when round ``r`` ends."""
        return self.first_epochs + r * self.round_epochs

    def check_loop(self, max_epochs: int, validates: bool, val_begin: int,
                   val_interval: int) -> None:
        """Raises ValueError where the loop does not fit the rounds: other
        ``max_epochs``, or a round's last epoch without validation.

        Args:
            max_epochs (int): the loop's epochs.
            validates (bool): whether the run has a validation loop.
            val_begin (int): the loop's first validated epoch.
            val_interval (int): its validation interval, epochs.
        """
        if max_epochs != self.total_epochs:
            raise ValueError(
                f'train_cfg.max_epochs is {max_epochs}, but {self.rounds} '
                f'self-training rounds of {self.round_epochs} epochs after '
                f'{self.first_epochs} need {self.total_epochs}')
        for r in range(self.rounds + 1):
            end = self.last_epoch(r)
            if validates and not (end >= val_begin and (
                    end % val_interval == 0 or end == self.total_epochs)):
                raise ValueError(
                    f'round {r} ends after epoch {end}, where the loop does '
                    f'not validate (val_interval={val_interval}); set '
                    'train_cfg.val_interval to a divisor of every round\'s '
                    'last epoch')

    def unsaved_ends(self, checkpoint_interval: int) -> List[int]:
        """The rounds' last epochs (but the run's) that a checkpoint
        interval does not save."""
        return [self.last_epoch(r) for r in range(self.rounds)
                if self.last_epoch(r) % checkpoint_interval]
