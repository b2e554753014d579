"""The stable-baselines3 callbacks of a training run (see :mod:`experiments.runs.training`).

Three callbacks, each doing one thing, chained with SB3's ``CallbackList``
(:class:`TrainingCallbacks`, built by :func:`make_callbacks`):

:class:`ProgressCallback`
    A tqdm progress bar over the run's total step count.
:class:`RolloutCheckpointCallback`
    The latest checkpoint every ``checkpoint_freq`` steps, taken at a rollout
    boundary (unlike SB3's ``CheckpointCallback``, which saves at any step and
    keeps every one): there the weights are those after every update of the
    steps counted.  It also tracks the step count of the last completed
    rollout, which an interrupted run saves.
:class:`ValidationCallback`
    One validation (mean final best cost on the validation set): a row in
    ``evaluations.csv``, ``best/`` and ``state.json`` updated on a strictly
    better score, then the ``on_validation`` hook (Ray Tune reports through
    it, :mod:`experiments.cluster.tune`).  A Ctrl-C during it is held until it is
    recorded (:func:`sigint_deferred`).  It is triggered every ``eval_freq``
    steps by :class:`EveryNSteps`, an ``EventCallback`` as SB3's
    ``EvalCallback`` is one.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EventCallback
from tqdm.auto import tqdm

from experiments.runs.rundir import (
    best_so_far,
    read_json,
    save_bundle,
    save_checkpoint,
    write_state,
)
from uavpath_env.model.atomic import atomic_write_text

if TYPE_CHECKING:
    from experiments.runs.train_config import TrainConfig

__all__ = [
    "EveryNSteps",
    "ProgressCallback",
    "RolloutCheckpointCallback",
    "TrainingCallbacks",
    "ValidationCallback",
    "make_callbacks",
    "sigint_deferred",
]


@contextlib.contextmanager
def sigint_deferred() -> Iterator[None]:
    """Let a validation finish (and be recorded) when Ctrl-C arrives during it.

    The first SIGINT is held until the block ends, then raised as
    ``KeyboardInterrupt``; a second one interrupts at once.  Outside the main
    thread, or with a handler other than Python's default, nothing changes.
    """
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    pending: list[int] = []

    def handler(signum: int, frame: Any) -> None:
        if pending:
            raise KeyboardInterrupt
        pending.append(signum)
        print(
            "\ninterrupt: finishing the validation in progress (Ctrl-C again to stop now)",
            file=sys.stderr,
        )

    signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if pending:
        raise KeyboardInterrupt


class ProgressCallback(BaseCallback):
    """A tqdm progress bar from the model's step count up to ``total`` steps.

    Parameters
    ----------
    total : int
        The run's total step count (the bar's end).
    """

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.pbar: Any = None

    def _on_training_start(self) -> None:

        self.pbar = tqdm(
            total=self.total,
            initial=self.model.num_timesteps,
            desc="train PPO",
            unit="step",
            dynamic_ncols=True,
        )

    def _on_step(self) -> bool:
        if self.pbar is not None:
            self.pbar.update(self.model.num_timesteps - self.pbar.n)
        return True

    def _on_training_end(self) -> None:
        if self.pbar is not None:
            self.pbar.close()


class RolloutCheckpointCallback(BaseCallback):
    """The latest checkpoint every ``cfg.checkpoint_freq`` steps, at a rollout boundary.

    Parameters
    ----------
    cfg : TrainConfig
        The run's configuration (``checkpoint_freq``, ``normalize``).
    run_dir : pathlib.Path
        The run directory (``checkpoints/`` is written).
    best : callable
        ``best()`` is the best validation score so far, saved in ``state.json``.

    Attributes
    ----------
    boundary : int or None
        The step count of the last rollout boundary (the start of the rollout
        being collected, or the end of the last one collected).
    collecting : bool
        Whether a rollout is being collected (its steps do not count yet).
    """

    def __init__(self, cfg: TrainConfig, run_dir: Path, best: Callable[[], float]) -> None:
        super().__init__()
        self.cfg = cfg
        self.run_dir = run_dir
        self.best = best
        self.last_ckpt = 0
        self.boundary: int | None = None
        self.collecting = False

    def _on_training_start(self) -> None:
        self.last_ckpt = self.boundary = self.model.num_timesteps

    def _on_rollout_start(self) -> None:
        t = self.boundary = self.model.num_timesteps
        self.collecting = True
        if t - self.last_ckpt >= self.cfg.checkpoint_freq:
            self.last_ckpt = t
            save_checkpoint(self.model, self.run_dir, self.cfg, self.best())

    def _on_rollout_end(self) -> None:
        # the rollout is complete: its steps count, whatever happens in the update
        self.collecting = False
        self.boundary = self.model.num_timesteps

    def _on_step(self) -> bool:
        return True


class EveryNSteps(EventCallback):
    """Trigger ``callback`` once ``n_steps`` steps have passed since the last trigger.

    As SB3's ``EveryNTimesteps``, but counting from the step count training
    starts (or resumes) at, not from 0.

    Parameters
    ----------
    n_steps : int
        Steps between two triggers.
    callback : BaseCallback
        Called (its ``on_step``) on each trigger.
    """

    def __init__(self, n_steps: int, callback: BaseCallback) -> None:
        super().__init__(callback)
        self.n_steps = n_steps
        self.last_trigger = 0

    def _on_training_start(self) -> None:
        self.last_trigger = self.model.num_timesteps
        super()._on_training_start()

    def _on_step(self) -> bool:
        t = self.model.num_timesteps
        if t - self.last_trigger >= self.n_steps:
            self.last_trigger = t
            return self._on_event()
        return True


class ValidationCallback(BaseCallback):
    """Validate the policy and record the score (``evaluations.csv``, ``best/``, the hook).

    Parameters
    ----------
    run_dir : pathlib.Path
        The run directory.
    normalize : bool
        Whether ``best/`` holds ``vecnormalize.pkl`` too.
    score : callable
        ``score(model)``: the validation score (mean final best cost, lower is
        better), for example :func:`experiments.runs.training.validate`.
    best : float
        The best score so far (``best/``'s; ``inf`` for none).
    on_validation : callable, optional
        Called as ``on_validation(timesteps, score, phase)`` after each
        validation is recorded (``best/`` included).
    """

    def __init__(
        self,
        run_dir: Path,
        normalize: bool,
        score: Callable[[Any], float],
        best: float,
        on_validation: Callable[[int, float, str], None] | None = None,
    ) -> None:
        super().__init__()
        self.run_dir = run_dir
        self.normalize = normalize
        self.score = score
        self.best = best
        self.on_validation = on_validation

    def _on_step(self) -> bool:
        self.validate(self.model.num_timesteps)
        return True

    def validate(self, t: int, phase: str = "periodic") -> None:
        """Validate at step ``t`` and record it; ``phase`` is ``"periodic"`` or ``"final"``."""
        with sigint_deferred():
            score = self.score(self.model)
            self.logger.record("validation/mean_best_cost", score)
            self._append_row({"timesteps": t, "mean_best_cost": score, "phase": phase})
            if math.isfinite(score) and score < self.best:
                self._save_best(t, score, phase)
            if self.on_validation is not None:  # e.g. Ray Tune's report (experiments.cluster.tune)
                self.on_validation(int(t), float(score), phase)

    def _append_row(self, row: dict[str, Any]) -> None:
        path = self.run_dir / "evaluations.csv"
        old = path.read_text(encoding="utf-8") if path.is_file() else ""
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
        if not old:
            w.writeheader()
        w.writerow(row)
        atomic_write_text(path, old + buf.getvalue())

    def _save_best(self, t: int, score: float, phase: str) -> None:
        run_dir = self.run_dir
        save_bundle(self.model, self.model.get_env(), run_dir / "best", self.normalize)
        self.best = score
        atomic_write_text(
            run_dir / "best" / "validation.json",
            json.dumps({"mean_best_cost": score, "timesteps": int(t), "phase": phase}, indent=2),
        )
        state = read_json(run_dir / "checkpoints" / "state.json")
        if "timesteps" in state:  # keep state.json in step with best/
            write_state(run_dir, state["timesteps"], score)


class TrainingCallbacks(CallbackList):
    """Progress, checkpoints and (scheduled) validation of a run, as one ``CallbackList``.

    Parameters
    ----------
    checkpoints : RolloutCheckpointCallback
    validation : ValidationCallback
        Kept for :attr:`best` and the final :meth:`validate` even when it is
        not scheduled (no validation set, ``eval_freq=0``).
    schedule : list of BaseCallback
        The callbacks SB3 calls, in order.
    """

    def __init__(
        self,
        checkpoints: RolloutCheckpointCallback,
        validation: ValidationCallback,
        schedule: list[BaseCallback],
    ) -> None:
        super().__init__(schedule)
        self.checkpoints = checkpoints
        self.validation = validation

    @property
    def best(self) -> float:
        """The best validation score so far (``inf`` for none)."""
        return self.validation.best

    @property
    def boundary(self) -> int | None:
        """The step count of the last rollout boundary (see :class:`RolloutCheckpointCallback`)."""
        return self.checkpoints.boundary

    @property
    def collecting(self) -> bool:
        """Whether a rollout is being collected."""
        return self.checkpoints.collecting

    def validate(self, t: int, phase: str = "periodic") -> None:
        """Validate now (:meth:`ValidationCallback.validate`)."""
        self.validation.validate(t, phase=phase)


def make_callbacks(
    cfg: TrainConfig,
    run_dir: Path,
    val_set: Any,
    score: Callable[[Any], float],
    on_validation: Callable[[int, float, str], None] | None = None,
) -> TrainingCallbacks:
    """The callbacks of a run: progress bar, rollout checkpoints, periodic validation.

    Parameters
    ----------
    cfg : TrainConfig
        ``progress``, ``total_timesteps``, ``checkpoint_freq``, ``eval_freq``
        and ``normalize`` are used.
    run_dir : pathlib.Path
        The run directory; its ``best/`` score is the one to beat.
    val_set : ScenarioSet or None
        The validation set (``None``: no validation).
    score : callable
        ``score(model)``: a validation score (lower is better).
    on_validation : callable, optional
        See :class:`ValidationCallback`.

    Returns
    -------
    TrainingCallbacks
    """
    validation = ValidationCallback(
        run_dir, cfg.normalize, score, best_so_far(run_dir), on_validation
    )
    checkpoints = RolloutCheckpointCallback(cfg, run_dir, lambda: validation.best)
    schedule: list[BaseCallback] = [ProgressCallback(cfg.total_timesteps)] if cfg.progress else []
    schedule.append(checkpoints)
    if cfg.eval_freq and val_set is not None:
        schedule.append(EveryNSteps(cfg.eval_freq, validation))
    return TrainingCallbacks(checkpoints, validation, schedule)
