"""pmrl.BipedSim: the simulated robot against independent references (scipy), determinism and
input validation at the Python boundary."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pmrl

FALL_HEIGHT_M = 0.38


def double_pendulum_rhs(params: dict[str, float]):
    """Lagrange equations of one leg hanging from a fixed hip, in absolute link angles
    a1 (thigh) and a2 (shin) from straight down, counter-clockwise positive:

        M(a) a'' + c(a, a') + g(a) = 0, with
        M11 = I1 + m1 c1² + m2 l1², M12 = m2 l1 c2 cos(a1 − a2), M22 = I2 + m2 c2²,
        c1 = m2 l1 c2 sin(a1 − a2) a2'², c2 = −m2 l1 c2 sin(a1 − a2) a1'²,
        g1 = (m1 c1 + m2 l1) g sin a1, g2 = m2 c2 g sin a2.
    """
    m1, m2 = params["thigh_mass_kg"], params["shin_mass_kg"]
    i1, i2 = params["thigh_inertia_kg_m2"], params["shin_inertia_kg_m2"]
    l1 = params["thigh_length_m"]
    c1, c2 = params["thigh_com_from_hip_m"], params["shin_com_from_knee_m"]
    g = params["gravity_m_s2"]

    def rhs(_t, y):
        a1, a2, w1, w2 = y
        s, c = math.sin(a1 - a2), math.cos(a1 - a2)
        mass = np.array(
            [[i1 + m1 * c1**2 + m2 * l1**2, m2 * l1 * c2 * c], [m2 * l1 * c2 * c, i2 + m2 * c2**2]]
        )
        force = -np.array(
            [
                m2 * l1 * c2 * s * w2**2 + (m1 * c1 + m2 * l1) * g * math.sin(a1),
                -m2 * l1 * c2 * s * w1**2 + m2 * c2 * g * math.sin(a2),
            ]
        )
        return [w1, w2, *np.linalg.solve(mass, force)]

    return rhs


def test_single_leg_matches_an_independent_double_pendulum_over_2_s():
    sim = pmrl.BipedSim(hanging=True)
    q, qd = sim.state()
    hip, knee = 0.4, 0.3
    q[2:4] = [hip, knee]  # the right leg hangs at rest, which the pinned hip keeps it in
    sim.set_state(q, qd)
    steps = 2000
    dt = sim.timestep
    states = sim.step_pd_many(np.zeros((steps, 4)), kp=0.0, kd=0.0)
    times = dt * np.arange(1, steps + 1)
    reference = solve_ivp(
        double_pendulum_rhs(sim.params),
        (0.0, times[-1]),
        [hip, hip - knee, 0.0, 0.0],
        t_eval=times,
        rtol=1e-10,
        atol=1e-12,
    )
    assert reference.success
    thigh = states[:, 2]
    shin = states[:, 2] - states[:, 3]
    error = max(np.abs(thigh - reference.y[0]).max(), np.abs(shin - reference.y[1]).max())
    print(f"double pendulum: max angle error over 2 s = {error:.2e} rad")
    # Rapier's first-order step (h = 1 ms) shifts the phase by O(h) per period: over the ~4
    # periods in 2 s about 1.5e-2 rad is measured at these amplitudes, and we allow twice that.
    # A sign, length or inertia mistake gives errors of the order of the amplitude (0.4 rad).
    assert error < 0.03
    np.testing.assert_array_equal(states[:, 4:6], 0.0)


def test_hanging_legs_conserve_energy_within_the_integrators_drift():
    sim = pmrl.BipedSim(hanging=True)
    rest = sim.energy()
    q, qd = sim.state()
    q[2:] = [0.5, 0.3, -0.4, 0.8]
    sim.set_state(q, qd)
    initial = sim.energy()
    energies = []
    for _ in range(2000):
        sim.step([0.0, 0.0, 0.0, 0.0])
        energies.append(sim.energy())
    drift = np.abs(np.array(energies) - initial).max()
    # First-order numerical dissipation, about 1 % of the swing energy per second (see
    # crates/biped_sim/tests/plant_physics.rs); 2 s allow 3 %.
    assert drift < 0.03 * (initial - rest)


def test_pd_holds_double_support_standing_for_5_s():
    sim = pmrl.BipedSim()
    q0, _ = sim.state()
    target = q0[2:].copy()
    k = np.array([4.0, 9.0, 4.0, 9.0])  # stance knees k = 9, hips k = 4 (§II-C)
    b = 0.1
    lowest = math.inf
    for _ in range(5000):
        q, qd = sim.state()
        tau = k * (target - q[2:]) - b * qd[2:]  # eq. 11
        sim.step(tau)
        lowest = min(lowest, sim.hip_height())
        assert sim.foot_contacts() == (True, True)
    assert lowest > FALL_HEIGHT_M + 0.02
    assert sim.time == pytest.approx(5.0)


def test_bulk_pd_steps_equal_single_steps_bit_for_bit():
    rng = np.random.default_rng(0)
    targets = 0.2 + 0.1 * rng.standard_normal((300, 4))
    kp, kd = np.array([4.0, 9.0, 4.0, 9.0]), 0.1
    bulk = pmrl.BipedSim().step_pd_many(targets, kp, kd)
    sim = pmrl.BipedSim()
    rows = []
    for target in targets:
        q, qd = sim.state()
        sim.step(kp * (target - q[2:]) - kd * qd[2:])
        rows.append(np.concatenate(sim.state()))
    np.testing.assert_array_equal(bulk, np.array(rows))


def test_identical_inputs_are_bit_identical_and_reset_restores_exactly():
    targets = np.tile([0.4, 0.6, -0.1, 0.3], (1500, 1))
    sim = pmrl.BipedSim()
    initial = sim.state()
    first = sim.step_pd_many(targets, 4.0, 0.1)
    second = pmrl.BipedSim().step_pd_many(targets, 4.0, 0.1)
    np.testing.assert_array_equal(first, second)
    sim.reset()
    assert sim.time == 0.0
    for now, then in zip(sim.state(), initial, strict=True):
        np.testing.assert_array_equal(now, then)
    np.testing.assert_array_equal(sim.step_pd_many(targets, 4.0, 0.1), first)


def test_params_dict_lists_every_value_and_overrides_apply():
    default = pmrl.BipedSim().params
    assert default["trunk_mass_kg"] == 2.0
    assert default["thigh_inertia_kg_m2"] == 6.9e-4
    assert default["joint_damping_n_m_s_rad"] == 0.0
    assert set(pmrl.BipedSim.param_info()) == set(default)
    metal = pmrl.BipedSim({"ground_friction": 0.3, "foot_radius_m": 0.025})
    assert metal.params == {**default, "ground_friction": 0.3, "foot_radius_m": 0.025}


def test_stance_state_and_named_queries_are_consistent():
    sim = pmrl.BipedSim()
    q, _ = sim.state()
    d, d_dot = sim.stance_state("left")
    assert d == pytest.approx(q[0] - sim.foot_position("left")[0])
    assert d_dot == 0.0
    assert sim.hip_height() == q[1]
    assert sim.hip_position() == (q[0], q[1])
    assert max(sim.foot_heights()) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    ("tau", "match"),
    [
        ([0.0, float("nan"), 0.0, 0.0], "tau"),
        ([0.0, 0.0, 0.0], "shape"),
        ([[0.0, 0.0, 0.0, 0.0]], "shape"),
        ("abc", "tau"),
        ([0.0, 1e9, 0.0, 0.0], "torques"),
    ],
)
def test_bad_torques_raise_before_anything_moves(tau, match):
    sim = pmrl.BipedSim()
    before = np.concatenate(sim.state())
    with pytest.raises(ValueError, match=match):
        sim.step(tau)
    np.testing.assert_array_equal(np.concatenate(sim.state()), before)
    assert sim.time == 0.0


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"thigh_mass_kg": -0.64}, "thigh_mass_kg"),
        ({"foot_radius_m": -0.01}, "foot_radius_m"),
        ({"ground_friction": float("nan")}, "ground_friction"),
        ({"thigh_mass": 1.0, "zzz": 2.0}, r'unknown keys \["thigh_mass", "zzz"\]'),
    ],
)
def test_bad_params_raise_value_error_naming_them(params, match):
    with pytest.raises(ValueError, match=match):
        pmrl.BipedSim(params)


def test_bad_states_targets_and_sides_raise_value_error():
    sim = pmrl.BipedSim(hanging=True)
    before = np.concatenate(sim.state())
    with pytest.raises(ValueError, match="q"):
        sim.set_state([0.0] * 5, [0.0] * 6)
    with pytest.raises(ValueError, match="qd"):
        sim.set_state([0.0] * 6, [0.0, 0.0, float("inf"), 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="hanging"):
        sim.set_state(sim.state()[0], [0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="targets"):
        sim.step_pd_many(np.zeros((10, 3)), 4.0, 0.1)
    with pytest.raises(ValueError, match="kp"):
        sim.step_pd_many(np.zeros((10, 4)), [4.0, 4.0], 0.1)
    with pytest.raises(ValueError, match="kd"):
        sim.step_pd_many(np.zeros((10, 4)), 4.0, -0.1)
    with pytest.raises(ValueError, match="side"):
        sim.stance_state("middle")  # type: ignore[arg-type]
    np.testing.assert_array_equal(np.concatenate(sim.state()), before)
