"""The success test and the learning scores of issue 14, on hand-made trials with known answers."""

from __future__ import annotations

import dataclasses

import pytest

import pmrl
from pmrl.learning_metrics import (
    best_window_mean,
    last_window_mean,
    learning_scores,
    trials_to_stable,
)
from pmrl.trainer import reset_seed, run_trial, trial_succeeds


@dataclasses.dataclass(frozen=True)
class Walk:
    trial: int
    trial_return: float
    success: bool = True
    distance_m: float = 0.0
    mean_speed_m_s: float = 0.0
    policy_restored: bool = False


def test_a_shuffle_that_stays_up_without_moving_is_no_success() -> None:
    assert not trial_succeeds(fell=False, timed_out=True, mean_speed_m_s=0.01, min_speed_m_s=0.15)
    assert not trial_succeeds(fell=False, timed_out=True, mean_speed_m_s=-0.3, min_speed_m_s=0.15)


def test_a_walk_at_0_2_m_s_to_the_limit_is_a_success() -> None:
    assert trial_succeeds(fell=False, timed_out=True, mean_speed_m_s=0.2, min_speed_m_s=0.15)
    assert trial_succeeds(fell=False, timed_out=True, mean_speed_m_s=0.15, min_speed_m_s=0.15)


def test_a_fall_or_a_trial_cut_short_is_no_success_at_any_speed() -> None:
    assert not trial_succeeds(fell=True, timed_out=True, mean_speed_m_s=0.5, min_speed_m_s=0.15)
    assert not trial_succeeds(fell=False, timed_out=False, mean_speed_m_s=0.5, min_speed_m_s=0.15)


def test_moving_averages_over_20_trials() -> None:
    # Returns 1..40: windows of 20 consecutive trials average 10.5 .. 30.5.
    records = [Walk(trial=t, trial_return=float(t)) for t in range(1, 41)]
    assert best_window_mean(records) == pytest.approx(30.5)
    assert last_window_mean(records) == pytest.approx(30.5)
    falling = [Walk(trial=t, trial_return=float(40 - t)) for t in range(1, 41)]
    assert best_window_mean(falling) == pytest.approx(29.5)
    assert last_window_mean(falling) == pytest.approx(9.5)
    # Evaluated every 5 trials: a window of 20 trials holds 4 evaluations.
    evaluations = [Walk(trial=t, trial_return=float(t)) for t in range(5, 41, 5)]
    assert last_window_mean(evaluations) == pytest.approx((25 + 30 + 35 + 40) / 4)
    assert best_window_mean([]) is None


def test_trials_to_stable_is_where_the_final_run_of_successes_begins() -> None:
    flags = [False, True, False, True, True, True]
    evaluations = [
        Walk(trial=5 * (i + 1), trial_return=0.0, success=f) for i, f in enumerate(flags)
    ]
    assert trials_to_stable(evaluations) == 20
    assert trials_to_stable([*evaluations, Walk(trial=35, trial_return=0, success=False)]) is None


def test_scores_of_a_run() -> None:
    records = [Walk(trial=t, trial_return=1.0) for t in range(1, 11)]
    evaluations = [
        Walk(trial=5, trial_return=0.5, success=False),
        Walk(trial=10, trial_return=2.0, distance_m=3.0, mean_speed_m_s=0.2),
    ]
    robust = [Walk(trial=k, trial_return=0, success=k != 1, distance_m=float(k)) for k in range(3)]
    scores = learning_scores(records, evaluations, robust)
    assert scores.trials_to_stable == 10
    assert scores.rollbacks == 0
    assert scores.final_success and scores.final_distance_m == 3.0
    assert scores.final_speed_m_s == 0.2
    assert (scores.robust_walks, scores.robust_starts) == (2, 3)
    assert scores.robust_median_distance_m == 1.0
    assert scores.last20_return == 1.0 and scores.greedy_best20_return == pytest.approx(1.25)


def test_rollbacks_count_the_evaluations_after_which_the_policy_was_restored() -> None:
    flags = [False, True, False, True, True]
    evaluations = [
        Walk(trial=5 * (i + 1), trial_return=1.0, policy_restored=f) for i, f in enumerate(flags)
    ]
    records = [Walk(trial=t, trial_return=1.0) for t in range(1, 26)]
    assert learning_scores(records, evaluations, []).rollbacks == 3
    assert learning_scores(records, [], []).rollbacks == 0


def test_the_trial_outcome_measures_distance_and_speed_from_the_first_section() -> None:
    config = pmrl.load_config("sim")
    walker = pmrl.Walker(config=config.walker)
    learner = pmrl.PoincareLearner(config.learner)
    first = walker.reset(seed=reset_seed(0, 1))
    outcome = run_trial(walker, learner, seed=reset_seed(0, 1), min_speed_m_s=0.15)
    # u ≡ 0 falls (README): no success, whatever the distance.
    assert outcome.fell and not outcome.success
    walked_s = outcome.duration_s - first.time
    assert outcome.mean_speed_m_s == pytest.approx(outcome.distance_m / walked_s, rel=1e-12)
