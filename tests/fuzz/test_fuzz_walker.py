"""Fuzzing pmrl.Walker and record_state_machine_gait: construction with config overrides,
reset and start_state seeds, run_option actions."""

from __future__ import annotations

import pytest
from fuzz_support import arrays_like, check_call, finite_floats, junk
from hypothesis import given
from hypothesis import strategies as st

import pmrl

NUMERIC_KEYS = sorted(
    key for key, value in pmrl.Walker.default_config().items() if isinstance(value, float)
)


def walker_state(walker: pmrl.Walker):
    return (*walker.state(), walker.done, walker.time)


@pytest.fixture(scope="module")
def walker():
    return pmrl.Walker()


@given(
    overrides=st.dictionaries(
        st.one_of(st.sampled_from(NUMERIC_KEYS), st.text(max_size=3)),
        st.one_of(finite_floats, st.floats(0.0, 2.0), junk),
        max_size=2,
    )
)
def test_construction_raises_only_value_or_type_error(overrides):
    check_call(lambda: pmrl.Walker(overrides))


@given(data=st.data())
def test_options_and_resets_stay_finite_and_rejections_change_nothing(walker, data):
    seeds = st.one_of(st.integers(-(2**70), 2**70), junk)
    actions = st.one_of(
        st.lists(st.floats(-0.6, 0.6), min_size=2, max_size=2),
        arrays_like(2),
        st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=2),
    )
    ok, _ = check_call(lambda: walker.reset(data.draw(seeds)), lambda: walker_state(walker))
    if not ok:
        walker.reset(0)
    for _ in range(data.draw(st.integers(1, 4))):
        if walker.done:
            break
        u = data.draw(actions)
        check_call(lambda u=u: walker.run_option(u), lambda: walker_state(walker))
    check_call(lambda: walker.start_state(data.draw(seeds)), None)


@given(
    options=st.dictionaries(
        st.sampled_from(["initial_hip_velocity_m_s", "skip_strides", "strides", "samples",
                         "fall_height_m"]),
        st.one_of(st.integers(-3, 10), st.floats(-1.0, 1.0), junk),
        max_size=2,
    )
)
def test_gait_recording_raises_only_value_type_or_gait_errors(options):
    ok, error = check_call(lambda: pmrl.record_state_machine_gait(**options),
                           allowed=(RuntimeError,))
    if not ok and isinstance(error, RuntimeError):
        assert "gait failed" in str(error)
