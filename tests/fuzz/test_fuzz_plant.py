"""Fuzzing pmrl.BipedSim: construction with parameter overrides, step, step_pd_many,
set_state and the named queries."""

from __future__ import annotations

import numpy as np
from fuzz_support import arrays_like, check_call, finite_floats, junk, moderate_floats
from hypothesis import given
from hypothesis import strategies as st

import pmrl

KEYS = sorted(pmrl.BipedSim.param_info())


def plant_state(sim: pmrl.BipedSim):
    return (*sim.state(), sim.time)


@given(
    overrides=st.dictionaries(
        st.one_of(st.sampled_from(KEYS), st.text(max_size=3)),
        st.one_of(finite_floats, st.floats(-1.0, 1.0), junk),
        max_size=3,
    ),
    hanging=st.booleans(),
)
def test_construction_raises_only_value_or_type_error(overrides, hanging):
    check_call(lambda: pmrl.BipedSim(overrides, hanging=hanging))


@given(data=st.data())
def test_steps_and_queries_stay_finite_and_rejections_change_nothing(data):
    sim = pmrl.BipedSim(hanging=data.draw(st.booleans()))
    torques = st.one_of(arrays_like(4), st.lists(st.floats(-1000, 1000), min_size=4, max_size=4))
    for _ in range(data.draw(st.integers(1, 10))):
        op = data.draw(st.sampled_from(["step", "step_pd_many", "set_state", "queries", "reset"]))
        if op == "step":
            tau = data.draw(torques)
            ok, _ = check_call(lambda tau=tau: sim.step(tau), lambda: plant_state(sim))
        elif op == "step_pd_many":
            rows = data.draw(st.integers(0, 60))
            targets = data.draw(st.one_of(
                st.just(np.zeros((rows, 4))),
                st.lists(st.lists(moderate_floats, min_size=4, max_size=4), max_size=60),
                arrays_like(4),
            ))
            kp = data.draw(st.one_of(st.floats(0, 1e4), arrays_like(4)))
            kd = data.draw(st.one_of(st.floats(0, 10), arrays_like(4)))
            check_call(lambda t=targets, kp=kp, kd=kd: sim.step_pd_many(t, kp, kd),
                       lambda: plant_state(sim))
        elif op == "set_state":
            q, qd = data.draw(arrays_like(6)), data.draw(arrays_like(6))
            check_call(lambda q=q, qd=qd: sim.set_state(q, qd), lambda: plant_state(sim))
        elif op == "reset":
            check_call(sim.reset)
        else:
            side = data.draw(st.one_of(st.sampled_from(["left", "right"]), junk))
            for query in (sim.energy, sim.hip_height, sim.hip_position, sim.hip_velocity,
                          sim.foot_heights, sim.foot_contacts, sim.state):
                check_call(query)
            check_call(lambda side=side: sim.stance_state(side), lambda: plant_state(sim))
            check_call(lambda side=side: sim.foot_position(side), lambda: plant_state(sim))
