"""Issue 15, item 3: long Rust calls end. They release the GIL, stop on Ctrl-C (or any signal
handler's exception) within a bounded number of ticks, and configurations whose trial could
not end in a sane time are refused at construction."""

from __future__ import annotations

import signal
import threading
import time

import numpy as np
import pytest

import pmrl

WALL_BOUND_S = 5.0
"""Generous wall-time bound on stopping (the hook is polled every 1000 ticks, ~8 ms)."""


class Alarm(Exception):
    """Raised by the test's SIGALRM handler."""


@pytest.fixture
def alarm_after():
    """``alarm_after(seconds)``: SIGALRM's handler raises :class:`Alarm` that long from now."""

    def handler(_signum, _frame):
        raise Alarm

    previous = signal.signal(signal.SIGALRM, handler)
    yield lambda seconds: signal.setitimer(signal.ITIMER_REAL, seconds)
    signal.setitimer(signal.ITIMER_REAL, 0.0)
    signal.signal(signal.SIGALRM, previous)


def floating_state_machine_walker() -> pmrl.Walker:
    """A walker whose reset runs the state machine for an hour of simulated time: without
    gravity no foot ever touches down, so it waits until the time limit (~30 s of computing)."""
    return pmrl.Walker(
        {"plant.gravity_m_s2": 0.0, "time_limit_s": 3600.0, "state_machine_steps": 6}
    )


def test_issue_15_a_walker_reset_stops_on_ctrl_c():
    """Issue 15: Walker({"period_s": 1e9, ...}).reset(0) spun for over 10 minutes after
    SIGINT. A long reset now raises KeyboardInterrupt soon after SIGINT, and the trial is
    over. Python's own Ctrl-C handler is installed for the test: a process started in the
    background by a shell without job control inherits SIGINT ignored, and Python then keeps
    it ignored (so CI launched that way would see no KeyboardInterrupt at all)."""
    walker = floating_state_machine_walker()
    timer = threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            walker.reset(0)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.monotonic() - start < WALL_BOUND_S
    assert walker.done
    with pytest.raises(RuntimeError, match="interrupted"):
        walker.run_option([0.0, 0.0])


def test_a_signal_handlers_own_exception_propagates_and_the_walker_starts_again(alarm_after):
    walker = floating_state_machine_walker()
    alarm_after(0.2)
    start = time.monotonic()
    with pytest.raises(Alarm):
        walker.reset(0)
    assert time.monotonic() - start < WALL_BOUND_S
    fresh = floating_state_machine_walker()
    for got, expected in zip(walker.start_state(1), fresh.start_state(1), strict=True):
        np.testing.assert_array_equal(got, expected)


def test_step_pd_many_stops_on_a_signal_and_leaves_the_plant_as_it_was(alarm_after):
    sim = pmrl.BipedSim(hanging=True)
    before, time_before = np.concatenate(sim.state()), sim.time
    targets = np.zeros((300_000, 4))
    alarm_after(0.2)
    start = time.monotonic()
    with pytest.raises(Alarm):
        sim.step_pd_many(targets, kp=4.0, kd=0.1)
    assert time.monotonic() - start < WALL_BOUND_S
    np.testing.assert_array_equal(np.concatenate(sim.state()), before)
    assert sim.time == time_before


def test_long_calls_release_the_gil():
    """Another Python thread keeps running while a walker call runs."""
    walker = pmrl.Walker()
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1

    thread = threading.Thread(target=count)
    thread.start()
    try:
        walker.reset(0)
        before = counter[0]
        for _ in range(20):
            if walker.run_option([0.5, 0.0]).done:
                break
        during = counter[0] - before
    finally:
        stop.set()
        thread.join()
    assert during > 0


@pytest.mark.parametrize(
    ("config", "match"),
    [
        ({"period_s": 1e9, "plant.gravity_m_s2": 0.0, "time_limit_s": 1e9}, "period_s"),
        ({"time_limit_s": 1e9}, "time_limit_s"),
        ({"time_limit_s": 3601.0}, "time_limit_s"),
        ({"step_limit": 10**6}, "step_limit"),
        ({"state_machine_steps": 10**6}, "state_machine_steps"),
        ({"plant.timestep_s": 1e-7}, "timestep_s"),
    ],
)
def test_issue_15_configurations_that_could_not_end_are_refused(config, match):
    with pytest.raises(ValueError, match=match):
        pmrl.Walker(config)


def test_issue_15_a_rejected_option_names_what_the_caller_passed_and_the_trial_goes_on():
    """Issue 15: run_option([300, 0]) blamed torques the caller never passed, and the trial
    was over. Now the error names u, nothing moved, and the trial continues."""
    walker = pmrl.Walker()
    walker.reset(0)
    before = np.concatenate(walker.state())
    with pytest.raises(ValueError, match=r"invalid u: got \[300.0, 0.0\]"):
        walker.run_option([300, 0])
    np.testing.assert_array_equal(np.concatenate(walker.state()), before)
    assert not walker.done
    assert walker.run_option([0.5, 0.0]).ticks > 0


@pytest.mark.parametrize("seed", [-1, 2**64, 10**30])
def test_issue_15_out_of_range_seeds_raise_value_error_not_overflow_error(seed):
    walker = pmrl.Walker()
    with pytest.raises(ValueError, match="seed"):
        walker.reset(seed)
    with pytest.raises(ValueError, match="seed"):
        walker.start_state(seed)


@pytest.mark.parametrize("seed", [1.5, "0", True])
def test_non_integer_seeds_raise_type_error(seed):
    with pytest.raises(TypeError, match="seed"):
        pmrl.Walker().reset(seed)


def test_numpy_integer_seeds_are_accepted_and_equal_python_ints():
    walker = pmrl.Walker()
    assert walker.reset(np.uint64(3)).ticks == walker.reset(3).ticks
