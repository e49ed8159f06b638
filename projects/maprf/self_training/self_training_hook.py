"""SelfTrainingHook: all rounds of MapRF's self-training (paper,
Algorithm 1) inside one mmengine Runner.

The run's epochs are split into rounds: round 0 trains on the config's
label set (elevation IPM), each later round on the pseudo labels that
:class:`SelfTrainingRound` makes from the previous round's map model. At
the first epoch of round r the hook runs the round's stages (predict,
match, train the MC-NeRF, label) into ``WORK_DIR/self_training/round_<r>/``,
switches the training dataloader to label set r (a new dataloader, so
that no worker keeps serving the old set), keeps or re-initialises the map
model and resets optimizer and LR schedule. At the last epoch of each
round it saves the round's map model (``round_<r>/map.pth``); after that
round's validation it writes the report (:func:`write_report`). The
stages step the runner's thread governor (:class:`ThreadGovernorHook`)
as its iterations do: a round beside another process follows the load.

Its state (round, label sets, the finished rounds' entries) goes into
every checkpoint, so ``--resume`` continues in the right round; a round's
stages record their outputs, so a run killed inside a stage redoes only
the unfinished one (labelling resumes scene by scene).
"""
import copy
import logging
import os.path as osp
import time
from typing import Dict, Optional, Sequence

from mmengine.device import get_device
from mmengine.hooks import Hook
from mmengine.logging import MMLogger, print_log
from mmengine.model import is_model_wrapper

from ..engine import runner_governor
from ..evaluation import label_quality
from ..registry import HOOKS
from ..utils import process_rank, read_image, wait_until
from .round_pictures import draw_round_sample
from .round_schedule import RoundSchedule
from .self_training_report import load_report, val_scores, write_report
from .self_training_round import SelfTrainingRound

__all__ = ['SelfTrainingHook']


@HOOKS.register_module()
class SelfTrainingHook(Hook):
    """Runs the self-training rounds of one training run.

    The config's ``train_cfg.max_epochs`` must be ``first_epochs +
    rounds * round_epochs`` and validation must run at the end of every
    round (``val_interval`` dividing each round's last epoch;
    :class:`RoundSchedule`). The round's components come from the config's
    ``self_training`` section. The hook reads the runner through its
    public interface only (its config, loops, model, hooks' calls).

    Args:
        rounds (int): self-training rounds after round 0 (paper: 3).
        first_epochs (int): round 0's epochs (on the config's label set).
        round_epochs (int, optional): each later round's epochs (default
            ``first_epochs``).
        reinit_model (bool): re-initialise the map model at each round's
            start (default: keep the previous round's weights).
        round_param_scheduler (list, optional): the LR schedule of rounds
            1 and later (default: the config's ``param_scheduler``, which
            then spans ``first_epochs``); every round starts it afresh.
        analysis_gt_file (str, optional): the training split's GT, for the
            report's label quality only; nothing trains on it. Leave it
            unset in weakly supervised runs whose GT must stay away.
        metric_prefix (str): the key prefix of the validation metric.
    """

    priority = 'ABOVE_NORMAL'  # before DistSamplerSeedHook seeds the loader

    def __init__(self, rounds: int = 3, first_epochs: int = 1,
                 round_epochs: Optional[int] = None,
                 reinit_model: bool = False,
                 round_param_scheduler: Optional[Sequence[dict]] = None,
                 analysis_gt_file: Optional[str] = None,
                 metric_prefix: str = 'chamfer'):
        self.schedule = RoundSchedule(rounds, first_epochs, round_epochs)
        self.rounds = rounds
        self.reinit_model = reinit_model
        self.round_param_scheduler = round_param_scheduler
        self.analysis_gt_file = analysis_gt_file
        self.metric_prefix = metric_prefix
        self.round = 0
        self.label_sets: Dict[int, str] = {}
        self.entries: Dict[int, dict] = {}
        self._served = None
        self._clock = None

    def _folder(self, runner, *names) -> str:
        return osp.join(runner.work_dir, 'self_training', *names)

    def _abs(self, runner, path: str) -> str:
        return path if osp.isabs(path) else osp.join(runner.work_dir, path)

    def before_run(self, runner) -> None:
        if 'self_training' not in runner.cfg:
            raise ValueError('SelfTrainingHook needs the config\'s '
                             'self_training section (configs/_base_/'
                             'self_training/)')
        loop = runner.train_loop
        self.schedule.check_loop(
            runner.max_epochs, runner.cfg.get('val_dataloader') is not None,
            loop.val_begin, loop.val_interval)
        interval = runner.cfg.get('default_hooks', {}).get(
            'checkpoint', {}).get('interval', 1)
        unsaved = self.schedule.unsaved_ends(interval)
        if unsaved:
            print_log(f'self-training: no checkpoint after epochs {unsaved} '
                      f'(checkpoint interval {interval}), where rounds end: '
                      'a run killed in the next round\'s stages resumes '
                      'from an earlier epoch', logger='current',
                      level=logging.WARNING)
        label_file = runner.cfg.train_dataloader.dataset.get('label_file')
        if not label_file:
            raise ValueError('round 0 trains on train_dataloader.dataset.'
                             'label_file, which the config does not set')
        self.label_sets[0] = osp.abspath(label_file)
        self._served = self.label_sets[0]

    # state in checkpoints
    def before_save_checkpoint(self, runner, checkpoint: dict) -> None:
        checkpoint['self_training'] = dict(
            round=self.round, label_sets={str(k): v for k, v in
                                          self.label_sets.items()},
            entries={str(k): v for k, v in self.entries.items()})

    def after_load_checkpoint(self, runner, checkpoint: dict) -> None:
        state = checkpoint.get('self_training')
        if not state or not runner.cfg.get('resume', False):
            return  # weights only (load_from), or a run without rounds
        self.round = state['round']
        self.label_sets.update({int(k): v for k, v in
                                state['label_sets'].items()})
        self.entries = {int(k): v for k, v in state['entries'].items()}
        # a round validated after this checkpoint was saved
        for earlier in load_report(self._folder(runner, 'report.json')):
            entry = self.entries.get(earlier['round'])
            if entry is not None and entry.get('val') is None:
                entry.update(val=earlier['val'],
                             label_quality=earlier['label_quality'])
                entry['seconds'].update(earlier['seconds'])

    # the rounds
    def before_train_epoch(self, runner) -> None:
        r = self.schedule.round_of(runner.epoch)
        if r > self.round:
            self._finish_unvalidated(runner)
            self._start_round(runner, r)
        self._serve(runner, self.label_sets[self.round])
        self._clock = time.perf_counter()

    def after_train_epoch(self, runner) -> None:
        entry = self._entry(self.round)
        seconds = entry['seconds']
        seconds['train'] = round(seconds.get('train', 0.0)
                                 + time.perf_counter() - self._clock, 1)
        if runner.epoch + 1 != self.schedule.last_epoch(self.round):
            return
        folder = self._folder(runner, f'round_{self.round}')
        runner.save_checkpoint(folder, 'map.pth', save_optimizer=False,
                               save_param_scheduler=False)
        entry['checkpoint'] = osp.relpath(osp.join(folder, 'map.pth'),
                                          runner.work_dir)
        if runner.cfg.get('val_dataloader') is None:
            self._finish(runner, None)

    def before_val_epoch(self, runner) -> None:
        self._clock = time.perf_counter()

    def after_val_epoch(self, runner, metrics: Optional[dict] = None
                        ) -> None:
        if (runner.epoch != self.schedule.last_epoch(self.round)
                or 'checkpoint' not in self._entry(self.round)):
            return
        self._entry(self.round)['seconds']['val'] = round(
            time.perf_counter() - self._clock, 1)
        self._finish(runner, metrics or {})

    def _entry(self, r: int) -> dict:
        return self.entries.setdefault(r, dict(
            round=r, label_set=None, checkpoint=None, val=None,
            label_quality=None, seconds={}))

    def _finish_unvalidated(self, runner) -> None:
        """A run killed between a round's last epoch and its validation
        validates it on resume (the loop would not)."""
        entry = self._entry(self.round)
        if (entry.get('val') is None
                and runner.cfg.get('val_dataloader') is not None
                and entry.get('checkpoint')):
            print_log(f'self-training: validating round {self.round} (its '
                      'validation was interrupted)', logger='current')
            runner.val_loop.run()

    def _finish(self, runner, metrics: Optional[dict]) -> None:
        """Round ``self.round`` is done: its entry, the report, the
        visualizer's scalars."""
        r = self.round
        entry = self._entry(r)
        # every round's, also those restored from a checkpoint saved
        # before that round's report was written
        for k, done in self.entries.items():
            done['label_set'] = osp.relpath(self.label_sets[k],
                                            runner.work_dir)
        entry['val'] = val_scores(metrics, prefix=self.metric_prefix) \
            if metrics is not None else None
        rank, _ = process_rank()
        if rank != 0:
            return
        if self.analysis_gt_file:
            entry['label_quality'] = label_quality(self.label_sets[r],
                                                   self.analysis_gt_file)
        write_report(self._folder(runner),
                     [self.entries[k] for k in sorted(self.entries)])
        scalars = {f'self_training/{key}_{space}_mAP': scores[space]['mAP']
                   for key in ('val', 'label_quality')
                   for scores in [entry.get(key)] if scores
                   for space in scores}
        if scalars:
            runner.visualizer.add_scalars(scalars, step=r)
        print_log(f'self-training: round {r} done; report in '
                  f'{self._folder(runner, "report.md")}', logger='current')

    def _start_round(self, runner, r: int) -> None:
        """Makes label set r from round r-1's map model, then resets the
        map model's training for round r."""
        rank, world_size = process_rank()
        checkpoint = self._abs(runner, self._entry(r - 1)['checkpoint'])
        wait_until(lambda: osp.isfile(checkpoint), checkpoint)
        out = self._folder(runner, f'round_{r}', 'labels.json')
        print_log(f'self-training: round {r} of {self.rounds}: pseudo '
                  f'labels from {checkpoint}', logger='current')
        report = SelfTrainingRound(
            runner.cfg, checkpoint, out,
            previous_labels=self.label_sets[r - 1], round_index=r,
            device=get_device(), rank=rank, world_size=world_size,
            governor=runner_governor(runner)).run()
        entry = self._entry(r)
        # a stage an interrupted run finished keeps the time it took then
        entry['seconds'].update({
            name: stage['seconds'] for name, stage in
            {**report['reused'], **report['stages']}.items()})
        if rank == 0:
            self._picture(runner, r, out)
        self.label_sets[r] = osp.abspath(out)
        self.round = r
        model = runner.model.module if is_model_wrapper(runner.model) \
            else runner.model
        if self.reinit_model:
            model.init_weights()
        logger = MMLogger.get_current_instance()
        level = logger.level
        logger.setLevel(logging.WARNING)  # not every parameter's lr again
        try:
            runner.optim_wrapper = runner.build_optim_wrapper(
                copy.deepcopy(runner.cfg.optim_wrapper))
        finally:
            logger.setLevel(level)
        runner.scale_lr(runner.optim_wrapper, runner.auto_scale_lr)
        self._serve(runner, self.label_sets[r])
        schedule = self.round_param_scheduler or runner.cfg.get(
            'param_scheduler')
        if schedule:
            runner.param_schedulers = runner.build_param_scheduler(
                copy.deepcopy(schedule))

    def _picture(self, runner, r: int, label_file: str) -> None:
        """Round r's sample picture (``round_<r>/sample.png``), also
        given to the visualizer."""
        png = self._folder(runner, f'round_{r}', 'sample.png')
        token = draw_round_sample(
            runner.cfg, label_file, png,
            osp.join(label_file + '.round', 'predictions.json'))
        runner.visualizer.add_image(
            'self_training/labels_vs_predictions', read_image(png), step=r)
        print_log(f'self-training: round {r}\'s labels of {token} against '
                  f'the predictions: {png}', logger='current')

    def _serve(self, runner, label_file: str) -> None:
        """The training dataloader serves ``label_file`` from now on."""
        if label_file == self._served:
            return
        loader_cfg = copy.deepcopy(runner.cfg.train_dataloader)
        loader_cfg.dataset.update(label_file=label_file, label_expect=None)
        randomness = runner.cfg.get('randomness') or {}
        runner.train_loop.dataloader = runner.build_dataloader(
            loader_cfg, seed=runner.seed,
            diff_rank_seed=randomness.get('diff_rank_seed', False))
        self._served = label_file
        print_log(f'self-training: training on {label_file}',
                  logger='current')
