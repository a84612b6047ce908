"""Training: trials of the walker driven by the learner, a run directory, checkpoints and resume.

Read top to bottom, the way a run goes:

1. :func:`train` makes (or, with ``resume``, reopens) ``runs/<run-name>/`` and writes the resolved
   configuration there as ``config.toml`` (the walker table with every one of the walker's keys,
   so the run directory says exactly what was simulated).
2. Each trial (:func:`run_trial`): ``walker.reset(seed)`` runs the manually designed initial step up
   to the first Poincaré section; then, section after section, ``learner.act`` draws the action
   (σ from the schedule for the 1-based trial number), ``walker.run_option`` walks the half cycle
   and ``learner.learn`` updates V, A and the section's map at once (online learning). The trial
   ends with a fall or when the walker's limit is reached (``time_limit_s`` of simulated time or
   ``step_limit`` touchdowns, the walker's keys). At the limit the walker stops mid-option: that
   partial option did not reach a section, so it is **not** learned from (its reward still counts
   in the trial's return); had it reached its section exactly at the limit it would be learned
   as a truncation (``timed_out``: the learner bootstraps from V there).
3. After each trial: optionally a greedy evaluation (σ = 0, no learning, no random numbers
   drawn) and the policy rollback after it (:func:`apply_policy_rollback`), the trial's row
   appended to ``trials.csv`` (and the evaluation's to ``evaluations.csv``, with whether the
   rollback restored the kept policy), flushed to the disk, then the checkpoint, written
   atomically: the models, the generator's state and how much of each appended file it covers
   (:mod:`pmrl._checkpoint`).
4. At the end: a greedy evaluation (``final_walk_s``), ``learning_curve.png`` (+ CSV, the paper's
   Fig. 5) and ``value_function.png`` (+ CSV, Fig. 6).

Determinism: all exploration noise comes from one generator seeded with ``trial.seed``; the walker
is reset with a seed derived from the run seed and the trial number (:func:`reset_seed`); the
learner draws nothing. A resumed run therefore continues bit for bit: the checkpoint holds the
models' bytes, the generator's state and the trial index, and each trial starts from a fresh reset.
"""

from __future__ import annotations

import dataclasses
import datetime
import os
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pmrl._atomic import write_csv
from pmrl._checkpoint import CheckpointWarning
from pmrl._core import Walker as SimulatedWalker
from pmrl._progress import Progress
from pmrl._records import RecordSpec
from pmrl._run_files import RunFiles
from pmrl.config import Config, TrialConfig, load_config
from pmrl.learner import PoincareLearner, SectionTransition
from pmrl.learning_metrics import LearningScores, learning_scores
from pmrl.schedules import success_scale

CONFIG_NAME = "config.toml"
TRIALS_NAME = "trials.csv"
EVALUATIONS_NAME = "evaluations.csv"
ROBUSTNESS_NAME = "robustness.csv"
CURVE_NAME = "learning_curve.png"
VALUE_NAME = "value_function.png"

WALL_CLOCK_COLUMNS = ("walker_wall_s", "learner_wall_s", "wall_s")
"""Columns of ``trials.csv`` measured on the wall clock; every other column is reproducible."""

PHASES = ("setup", "trials", "evaluations", "checkpoints", "robust_walks", "figures")
"""Phases of :func:`train` timed in :attr:`TrainResult.phase_wall_s`: opening the run (walker,
``config.toml``, the first checkpoint), the training trials, the greedy evaluations, the
per-trial records and checkpoints, the final policy's perturbed walks, the figures."""


class SectionResult(Protocol):
    """What a walker reports at a Poincaré section, a fall or the trial's limit (as read here)."""

    @property
    def x(self) -> NDArray[np.float64]: ...
    @property
    def section(self) -> int | None: ...
    @property
    def discounted_reward(self) -> float: ...
    @property
    def discount(self) -> float: ...
    @property
    def reward(self) -> float: ...
    @property
    def ticks(self) -> int: ...
    @property
    def fell(self) -> bool: ...
    @property
    def timed_out(self) -> bool: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def hip_position(self) -> tuple[float, float]: ...


class Walker(Protocol):
    """The seam of DESIGN.md: the simulated ``pmrl.Walker`` and a hardware walker both honour it."""

    @property
    def config(self) -> dict[str, Any]: ...
    def reset(self, seed: int = 0) -> SectionResult: ...
    def run_option(self, u: ArrayLike) -> SectionResult: ...


@dataclasses.dataclass(frozen=True)
class TrialRecord:
    """One training trial, as a row of ``trials.csv`` (column ``return`` is ``trial_return``)."""

    trial: int
    """1-based trial number."""
    trial_return: float
    """Accumulated (undiscounted) reward of the trial's options (the initial step's excluded)."""
    duration_s: float
    """Simulated time from the reset to the trial's end (fall or limit) [s]."""
    steps: int
    """Touchdowns walked in the trial, the initial step's included."""
    distance_m: float
    """Forward hip travel from the first Poincaré section (where the first option starts) to the
    trial's end [m]; negative when the robot went backwards."""
    mean_speed_m_s: float
    """``distance_m`` over the simulated time from the first section to the end [m/s]."""
    options: int
    """Options (half cycles) the learner chose; all but a last one cut by the limit learned."""
    fell: bool
    """The trial ended in a fall."""
    success: bool
    """The trial reached its limit without a fall at a mean forward speed of at least
    ``trial.min_speed_m_s`` (:func:`trial_succeeds`)."""
    sigma: float
    """Exploration σ of the trial [rad]."""
    rf_value: int
    """Receptive fields of V after the trial."""
    rf_policy: int
    """Receptive fields of the policy mean A after the trial."""
    rf_map1: int
    """Receptive fields of f₁ (φ = π/2 → 3π/2) after the trial."""
    rf_map2: int
    """Receptive fields of f₂ (φ = 3π/2 → π/2) after the trial."""
    sim_ticks: int
    """1 ms simulation ticks walked in the trial."""
    walker_wall_s: float
    """Wall time inside the walker (reset and options: the Rust simulation) [s]."""
    learner_wall_s: float
    """Wall time inside ``learner.act`` and ``learner.learn`` [s]."""
    wall_s: float
    """Wall time of the whole trial, bookkeeping and checkpoint included [s]."""

    @staticmethod
    def csv_header() -> list[str]:
        """Column names of ``trials.csv``."""
        names = [f.name for f in dataclasses.fields(TrialRecord)]
        return ["return" if name == "trial_return" else name for name in names]

    def csv_row(self) -> list[Any]:
        """The values in :meth:`csv_header` order (floats written exactly, with ``repr``)."""
        return [_csv_value(getattr(self, f.name)) for f in dataclasses.fields(TrialRecord)]


@dataclasses.dataclass(frozen=True)
class GreedyWalk:
    """A greedy trial (σ = 0, no learning) of the policy: what :class:`Evaluation` measures, and
    a row of ``robustness.csv`` (the final policy's walk from a perturbed start, ``trial`` the
    walker's reset seed)."""

    trial: int
    walk_s: float
    """Simulated time walked before a fall or the limit [s]."""
    steps: int
    fell: bool
    success: bool
    trial_return: float
    """Accumulated reward of the greedy trial's options."""
    distance_m: float
    """Forward hip travel from the first section to the end [m] (as ``TrialRecord``)."""
    mean_speed_m_s: float
    """Mean forward hip speed from the first section to the end [m/s]."""


@dataclasses.dataclass(frozen=True)
class Evaluation(GreedyWalk):
    """The greedy trial after training trial ``trial``, a row of ``evaluations.csv``: the walk's
    measures, then what the policy rollback did after it."""

    policy_restored: bool
    """Whether the trainer restored the kept policy after this evaluation
    (:func:`apply_policy_rollback`): True when its return fell more than
    ``trial.rollback_margin``·|best| below best, the highest return of the successful evaluations
    before it; always False with ``rollback_margin = 0``. Such a row is the walk of the policy
    that dropped, except the last: after the last trial the restored policy is evaluated again,
    and that walk is the row written, with ``policy_restored`` True (the last row is then the
    restored policy's walk, the final policy's)."""


@dataclasses.dataclass(frozen=True)
class TrainResult:
    """What :func:`train` returns: the learner, the records and where the files are."""

    learner: PoincareLearner
    records: tuple[TrialRecord, ...]
    evaluations: tuple[Evaluation, ...]
    run_dir: Path
    config: Config
    robust_walks: tuple[GreedyWalk, ...] = ()
    """The final policy's greedy walks from perturbed starts (``trial.robust_starts`` of them;
    none when ``train`` was given its own walker)."""
    phase_wall_s: dict[str, float] = dataclasses.field(default_factory=dict)
    """Wall time of this call by phase [s] (:data:`PHASES`); trials' walker and learner time are
    in the records. For benches/reproduce.py's time accounting, not reproducible."""

    @property
    def first_success_trial(self) -> int | None:
        """The first trial that succeeded (limit, no fall, ``trial.min_speed_m_s``), or None."""
        return next((r.trial for r in self.records if r.success), None)

    @property
    def final_evaluation(self) -> Evaluation | None:
        """The greedy trial after the last training trial (None before the run ended)."""
        last = self.evaluations[-1] if self.evaluations else None
        return last if last is not None and last.trial == self.config.trial.n_trials else None

    @property
    def final_walk_s(self) -> float | None:
        """Simulated time the final greedy policy walked [s] (None before the last trial)."""
        final = self.final_evaluation
        return None if final is None else final.walk_s

    @property
    def scores(self) -> LearningScores:
        """How well and how steadily the run learned (see :mod:`pmrl.learning_metrics`)."""
        return learning_scores(self.records, self.evaluations, self.robust_walks)

    @property
    def curve_png(self) -> Path:
        """The learning curve figure of the run."""
        return self.run_dir / CURVE_NAME

    def verdict(self) -> str:
        """One line: when the robot first walked to the limit and how far the final policy walks."""
        limit = _limit_text(self.config.walker)
        first = self.first_success_trial
        speed = f"≥ {self.config.trial.min_speed_m_s:g} m/s"
        head = (
            f"walked {limit} at {speed} first at trial {first}"
            if first is not None
            else f"no {limit} walk at {speed} in {len(self.records)} trials"
        )
        final = self.final_evaluation
        if final is None:
            return head
        return (
            f"{head}; the final greedy policy walks {final.walk_s:.1f} s, "
            f"{final.distance_m:.2f} m ({'success' if final.success else 'no success'})"
        )


class TrainingInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`train`: the run is saved up to its last complete trial.

    A ``KeyboardInterrupt``, so scripts still stop; ``run_dir`` and ``completed_trials`` say where
    to resume from (``pmrl train --resume <run_dir>``).
    """

    def __init__(self, run_dir: Path, completed_trials: int) -> None:
        super().__init__(f"stopped after trial {completed_trials}; resume from {run_dir}")
        self.run_dir = run_dir
        self.completed_trials = completed_trials


def reset_seed(run_seed: int, trial: int, *, evaluation: bool = False) -> int:
    """The seed given to ``walker.reset`` for ``trial`` of the run seeded ``run_seed`` (a uint32).

    Derived through :class:`numpy.random.SeedSequence`, so neighbouring seeds and trials give
    unrelated streams, and independent of the exploration generator.
    """
    sequence = np.random.SeedSequence([run_seed, trial, int(evaluation)])
    return int(sequence.generate_state(1)[0])


@dataclasses.dataclass(frozen=True)
class TrialOutcome:
    """What :func:`run_trial` measured."""

    trial_return: float
    duration_s: float
    steps: int
    distance_m: float
    mean_speed_m_s: float
    options: int
    fell: bool
    success: bool
    sim_ticks: int
    walker_wall_s: float
    learner_wall_s: float


def trial_succeeds(
    *, fell: bool, timed_out: bool, mean_speed_m_s: float, min_speed_m_s: float
) -> bool:
    """Issue 14's success test: the trial reached its limit (``timed_out``) without a fall, at a
    mean forward hip speed of at least ``min_speed_m_s`` over the trial. A shuffle that stays up
    without getting anywhere is no success."""
    return timed_out and not fell and mean_speed_m_s >= min_speed_m_s


def run_trial(
    walker: Walker,
    learner: PoincareLearner,
    *,
    seed: int,
    sigma: float = 0.0,
    rng: np.random.Generator | None = None,
    min_speed_m_s: float = 0.0,
) -> TrialOutcome:
    """Walk one trial from ``walker.reset(seed)`` until a fall or the walker's limit.

    With a generator ``rng`` the trial trains: actions ``learner.act(x, sigma, rng)`` and a
    ``learner.learn`` after every option that reached a section or fell. Without one it
    evaluates: greedy actions, no learning, no random numbers drawn. The outcome's ``success``
    is :func:`trial_succeeds` with ``min_speed_m_s`` (the run's ``trial.min_speed_m_s``).
    """
    walker_s = learner_s = 0.0
    start = time.perf_counter()
    first = here = last = walker.reset(seed=seed)
    walker_s += time.perf_counter() - start
    ticks, trial_return, options = first.ticks, 0.0, 0
    while not (last.fell or last.timed_out):
        assert here.section is not None, "a walker that neither fell nor timed out is at a section"
        start = time.perf_counter()
        u = learner.greedy(here.x) if rng is None else learner.act(here.x, sigma, rng)
        middle = time.perf_counter()
        last = walker.run_option(u)
        end = time.perf_counter()
        walker_s += end - middle
        complete = last.fell or last.section is not None
        if rng is not None and complete:
            learner.learn(
                SectionTransition(
                    x=here.x,
                    section=here.section,
                    u=u,
                    reward=last.discounted_reward,
                    discount=last.discount,
                    x_next=None if last.fell else last.x,
                    fell=last.fell,
                    timed_out=last.timed_out,
                    torque_cost=_torque_cost(learner, last),
                    sigma=sigma,
                )
            )
        learner_s += (middle - start) + (time.perf_counter() - end)
        ticks += last.ticks
        trial_return += last.reward
        options += 1
        here = last
    distance = last.hip_position[0] - first.hip_position[0]
    walked_s = last.time - first.time
    speed = distance / walked_s if walked_s > 0 else 0.0
    return TrialOutcome(
        trial_return=trial_return,
        duration_s=last.time,
        steps=last.steps,
        distance_m=distance,
        mean_speed_m_s=speed,
        options=options,
        fell=last.fell,
        success=trial_succeeds(
            fell=last.fell,
            timed_out=last.timed_out,
            mean_speed_m_s=speed,
            min_speed_m_s=min_speed_m_s,
        ),
        sim_ticks=ticks,
        walker_wall_s=walker_s,
        learner_wall_s=learner_s,
    )


def _torque_cost(learner: PoincareLearner, result: SectionResult) -> float:
    """The option's torque term, read only by ``learner.policy_gradient = "value_cost"``, which
    needs a walker that reports it (``pmrl.Walker``'s ``reward_torque``)."""
    if learner.config.policy_gradient != "value_cost" or result.fell:
        return 0.0
    return float(getattr(result, "reward_torque"))  # noqa: B009 (not in the SectionResult seam)


def train(
    config: Config | None = None,
    *,
    out_dir: str | os.PathLike[str] = "runs",
    run_name: str | None = None,
    resume: str | os.PathLike[str] | None = None,
    progress: bool = True,
    walker: Walker | None = None,
) -> TrainResult:
    """Train the learner on the walker for ``config.trial.n_trials`` trials; see the module doc.

    ``config`` defaults to the ``sim`` preset. The run goes to ``out_dir/run_name`` (default name:
    ``seed<seed>-<UTC time>``; a directory holding a run is refused, one without a checkpoint is
    started again in place). ``resume`` reopens a run directory instead and continues after its
    newest usable checkpoint with the configuration saved there (``config``, if given, must equal
    it; so must the directory's ``config.toml``); see :mod:`pmrl._run_files`. One process at a
    time holds a run directory. ``walker`` defaults to
    ``pmrl.Walker(config=config.walker)``; ``walker.config`` (every walker key, resolved) replaces
    the walker table in the saved and returned configuration.
    Ctrl-C raises :class:`TrainingInterrupted` once the last complete trial is saved.
    """
    simulated = walker is None
    phases = dict.fromkeys(PHASES, 0.0)
    clock = time.perf_counter()
    if resume is not None:
        run, config, walker, learner, rng = _reopen_run(Path(resume), config, walker)
    else:
        run, config, walker, learner, rng = _create_run(config, walker, Path(out_dir), run_name)
    run_dir = run.run_dir
    records: list[TrialRecord] = run.records[TRIALS_NAME]
    evaluations: list[Evaluation] = run.records[EVALUATIONS_NAME]
    limits = config.trial
    bar = Progress(limits.n_trials) if progress else None
    clock = _lap(phases, "setup", clock)
    try:
        with run:
            for trial in range(len(records) + 1, limits.n_trials + 1):
                started = time.perf_counter()
                sigma = config.schedule(trial)
                if limits.success_scale_rate > 0:
                    learner.set_exploration_scale(
                        _success_scale(config, learner, records, evaluations)
                    )
                seed = reset_seed(limits.seed, trial)
                outcome = run_trial(
                    walker,
                    learner,
                    seed=seed,
                    sigma=sigma,
                    rng=rng,
                    min_speed_m_s=limits.min_speed_m_s,
                )
                clock = _lap(phases, "trials", clock)
                if _evaluates_after(trial, limits):
                    evaluations.append(
                        _evaluate_and_roll_back(walker, learner, limits, trial, evaluations)
                    )
                clock = _lap(phases, "evaluations", clock)
                counts = learner.rf_counts()
                record = TrialRecord(
                    trial=trial,
                    sigma=sigma,
                    rf_value=counts["value"],
                    rf_policy=counts["policy"],
                    rf_map1=counts["map1"],
                    rf_map2=counts["map2"],
                    wall_s=time.perf_counter() - started,
                    **{f.name: getattr(outcome, f.name) for f in dataclasses.fields(TrialOutcome)},
                )
                records.append(record)
                _save(run, config, learner, rng, records, evaluations)
                clock = _lap(phases, "checkpoints", clock)
                if bar is not None:
                    bar.update(
                        trial,
                        trial_return=record.trial_return,
                        steps=record.steps,
                        sigma=sigma,
                        first_success_trial=next((r.trial for r in records if r.success), None),
                    )
    except KeyboardInterrupt:
        # Memory may be mid-trial; the checkpoint on disk is the last complete trial.
        raise TrainingInterrupted(run_dir, run.completed_trials) from None
    finally:
        if bar is not None:
            bar.close()

    clock = time.perf_counter()
    robust = _robust_walks(config, learner) if simulated else []
    write_csv(
        run_dir / ROBUSTNESS_NAME,
        _robustness_header(),
        ([_csv_value(v) for v in dataclasses.astuple(e)] for e in robust),
    )
    clock = _lap(phases, "robust_walks", clock)
    _write_figures(run_dir, learner)
    _lap(phases, "figures", clock)
    return TrainResult(
        learner=learner,
        records=tuple(records),
        evaluations=tuple(evaluations),
        run_dir=run_dir,
        config=config,
        robust_walks=tuple(robust),
        phase_wall_s=phases,
    )


def _success_scale(
    config: Config,
    learner: PoincareLearner,
    records: Sequence[TrialRecord],
    evaluations: Sequence[Evaluation],
) -> float:
    """The factor on σ for the next trial under ``trial.success_scale_rate``: the success rule
    (:func:`pmrl.schedules.success_scale`) over the exploratory trials after the first
    successful greedy evaluation. It is derived from the run's records, not stored, so a resumed
    run explores exactly as an uninterrupted one."""
    walked = next((e.trial for e in evaluations if e.success), None)
    successes = [] if walked is None else [r.success for r in records if r.trial > walked]
    return success_scale(
        successes,
        rate=config.trial.success_scale_rate,
        target=config.trial.success_scale_target,
        low=learner.config.sigma_scale_min,
        high=learner.config.sigma_scale_max,
    )


def _lap(phases: dict[str, float], phase: str, since: float) -> float:
    """Adds the wall time from ``since`` to now to ``phase``; returns now."""
    now = time.perf_counter()
    phases[phase] += now - since
    return now


def _robust_walks(config: Config, learner: PoincareLearner) -> list[GreedyWalk]:
    """The final policy's greedy walks from ``trial.robust_starts`` perturbed starts: walker reset
    seeds 0, 1, …, the same for every run, with the trial table's start noise."""
    limits = config.trial
    if limits.robust_starts == 0:
        return []
    noisy = SimulatedWalker(
        config={
            **config.walker,
            "initial_angle_noise_rad": limits.robust_angle_noise_rad,
            "initial_velocity_noise_m_s": limits.robust_velocity_noise_m_s,
        }
    )
    return [
        _greedy_walk(k, run_trial(noisy, learner, seed=k, min_speed_m_s=limits.min_speed_m_s))
        for k in range(limits.robust_starts)
    ]


def _greedy_walk(trial: int, outcome: TrialOutcome) -> GreedyWalk:
    return GreedyWalk(
        trial=trial,
        walk_s=outcome.duration_s,
        steps=outcome.steps,
        fell=outcome.fell,
        success=outcome.success,
        trial_return=outcome.trial_return,
        distance_m=outcome.distance_m,
        mean_speed_m_s=outcome.mean_speed_m_s,
    )


def _robustness_header() -> list[str]:
    return [f.name for f in dataclasses.fields(GreedyWalk)]


def _write_figures(run_dir: Path, learner: PoincareLearner) -> None:
    # Imported here: matplotlib costs ~0.5 s of import, paid only when figures are drawn.
    from pmrl.figures import learning_curve, value_function

    title = f"Learning curve ({run_dir.name})"
    learning_curve(
        run_dir / TRIALS_NAME, run_dir / CURVE_NAME, title=title,
        greedy=run_dir / EVALUATIONS_NAME,
    )
    value_function(learner, run_dir / VALUE_NAME)


def _make_walker(config: Config) -> Walker:
    return SimulatedWalker(config=config.walker)


def _resolved(config: Config, walker: Walker) -> Config:
    """``config`` with its walker table replaced by every key of the walker it made."""
    return dataclasses.replace(config, walker=dict(walker.config))


def _evaluate(
    walker: Walker, learner: PoincareLearner, limits: TrialConfig, trial: int
) -> GreedyWalk:
    seed = reset_seed(limits.seed, trial, evaluation=True)
    outcome = run_trial(walker, learner, seed=seed, min_speed_m_s=limits.min_speed_m_s)
    return _greedy_walk(trial, outcome)


def apply_policy_rollback(
    learner: PoincareLearner,
    *,
    success: bool,
    trial_return: float,
    best: float | None,
    margin: float,
) -> bool:
    """The policy rollback (``trial.rollback_margin`` = ``margin``) after one greedy evaluation
    that returned ``trial_return`` (``success``: it passed the success test); ``best`` is the
    highest return of the earlier evaluations that succeeded (None: none did). Returns whether
    the policy was restored.

    An evaluation that succeeds at or above ``best`` has the learner keep its policy
    (:meth:`PoincareLearner.keep_policy`), so the kept policy is always the best one's; one whose
    return is below best − margin·|best| restores it (:meth:`PoincareLearner.
    restore_kept_policy`). ``margin = 0`` does nothing.
    """
    if margin == 0:
        return False
    if success and (best is None or trial_return >= best):
        learner.keep_policy()
        return False
    if best is not None and trial_return < best - margin * abs(best):
        learner.restore_kept_policy()
        return True
    return False


def _evaluate_and_roll_back(
    walker: Walker,
    learner: PoincareLearner,
    limits: TrialConfig,
    trial: int,
    earlier: Sequence[Evaluation],
) -> Evaluation:
    """The greedy evaluation after ``trial``, with :func:`apply_policy_rollback` after it and
    whether that restored the policy (:attr:`Evaluation.policy_restored`).

    After the last trial a restored policy is evaluated again, and that walk is the one
    returned: the final evaluation is the final policy's. ``best`` is derived from the earlier
    evaluations, not stored, so a resumed run rolls back exactly as an uninterrupted one (the
    kept policy is in the learner's checkpoint).
    """
    walk = _evaluate(walker, learner, limits, trial)
    restored = apply_policy_rollback(
        learner,
        success=walk.success,
        trial_return=walk.trial_return,
        best=max((e.trial_return for e in earlier if e.success), default=None),
        margin=limits.rollback_margin,
    )
    if restored and trial == limits.n_trials:
        walk = _evaluate(walker, learner, limits, trial)
    return Evaluation(**dataclasses.asdict(walk), policy_restored=restored)


def _evaluates_after(trial: int, limits: TrialConfig) -> bool:
    every = limits.evaluate_every
    return trial == limits.n_trials or (every > 0 and trial % every == 0)


def _save(
    run: RunFiles,
    config: Config,
    learner: PoincareLearner,
    rng: np.random.Generator,
    records: Sequence[TrialRecord],
    evaluations: Sequence[Evaluation],
) -> None:
    """Append the new records and evaluations, then checkpoint after ``len(records)`` trials."""
    run.save(
        config=config.to_dict(),
        learner=learner,
        rng=rng,
        records={TRIALS_NAME: records, EVALUATIONS_NAME: evaluations},
        completed_trials=len(records),
    )


def _record_files() -> dict[str, RecordSpec]:
    """The record files a run appends to, one row per trial or per greedy evaluation."""
    evaluation_columns = tuple(f.name for f in dataclasses.fields(Evaluation))
    return {
        TRIALS_NAME: RecordSpec(
            TrialRecord,
            tuple(TrialRecord.csv_header()),
            one_per_trial=True,
            row=TrialRecord.csv_row,
        ),
        EVALUATIONS_NAME: RecordSpec(Evaluation, evaluation_columns),
    }


_Opened = tuple[RunFiles, Config, Walker, PoincareLearner, np.random.Generator]
"""A run held for training: its files, resolved configuration, walker, learner and generator."""


def _create_run(
    config: Config | None, walker: Walker | None, out_dir: Path, run_name: str | None
) -> _Opened:
    config = load_config("sim") if config is None else config
    if not isinstance(config, Config):
        raise TypeError(f"config = {config!r}: expected a pmrl.Config (see pmrl.load_config)")
    walker = _make_walker(config) if walker is None else walker
    config = _resolved(config, walker)
    name = run_name or _default_run_name(config)
    run = RunFiles.create(out_dir, name, _record_files(), CONFIG_NAME)
    try:
        return _begin(run, config, walker)
    except BaseException:
        run.close()
        raise


def _reopen_run(run_dir: Path, config: Config | None, walker: Walker | None) -> _Opened:
    """The run in ``run_dir`` at its newest usable checkpoint, its record files cut to it; a
    directory without a checkpoint (a run killed before its first) starts again from trial 1."""
    run = RunFiles.reopen(run_dir, _record_files(), CONFIG_NAME)
    try:
        saved = run.saved_config()
        walker = _make_walker(saved) if walker is None else walker
        if config is not None and _resolved(config, _make_walker(config)) != saved:
            raise ValueError(f"config differs from the one saved in {run_dir}: resume takes none")
        if run.state is None:
            warnings.warn(
                f"{os.fspath(run_dir)!r} holds no checkpoint (stopped before its first): "
                "starting it again from trial 1",
                CheckpointWarning,
                stacklevel=3,
            )
            return _begin(run, _resolved(saved, walker), walker)
        return run, saved, walker, run.state["learner"], run.state["rng"]
    except BaseException:
        run.close()
        raise


def _begin(run: RunFiles, config: Config, walker: Walker) -> _Opened:
    """A run's first checkpoint: ``config.toml``, empty record files, the untrained learner."""
    run.start(config.to_toml())
    learner = PoincareLearner(config.learner)
    rng = np.random.default_rng(config.trial.seed)
    _save(run, config, learner, rng, [], [])
    return run, config, walker, learner, rng


def _limit_text(walker_config: dict[str, Any]) -> str:
    steps = walker_config.get("step_limit", 0)
    if steps:
        return f"{steps:g} steps"
    seconds = walker_config.get("time_limit_s")
    return "to the limit" if seconds is None else f"{seconds:g} s"


def _default_run_name(config: Config) -> str:
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%d-%H%M%S")
    return f"seed{config.trial.seed}-{stamp}"


def _csv_value(value: Any) -> Any:
    return repr(value) if isinstance(value, float) else value
