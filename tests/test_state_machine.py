"""The state-machine walking controller's recorded gait as a nominal pattern, and the robot
preset that lets the state machine walk the first six steps."""

import numpy as np
import pytest

import pmrl


def test_recorded_gait_becomes_a_pattern_within_the_detection_tolerance():
    phases, hip, knee, stride = pmrl.record_state_machine_gait()
    assert phases.shape == hip.shape == knee.shape == (100,)
    np.testing.assert_allclose(np.diff(phases), 2 * np.pi / 100)
    assert 0.4 < stride < 1.2
    pattern = pmrl.NominalPattern.from_samples(phases, hip, knee, tolerance=0.05)
    desired = pattern.desired(phases)  # left leg at φ: columns 0 and 1
    assert np.max(np.abs(desired[:, 0] - hip)) <= 0.05 + 1e-9
    assert np.max(np.abs(desired[:, 1] - knee)) <= 0.05 + 1e-9
    assert 4 <= len(pattern.via_points("knee")[0]) < 50
    assert pattern.selected("knee"), "late-swing knee via-points to modulate"
    # Stance, then swing with the knee flexed to clear the foot (most flexed after mid-stride).
    assert phases[np.argmax(knee)] > np.pi and knee.max() > knee[0] + 0.3


def test_the_state_machine_needs_a_push_and_bad_keys_are_named():
    with pytest.raises(RuntimeError, match="fell"):
        pmrl.record_state_machine_gait(initial_hip_velocity=0.0)
    with pytest.raises(ValueError, match="nope"):
        pmrl.record_state_machine_gait(state_machine={"nope": 1.0})
    with pytest.raises(ValueError, match="foot_radius_m"):
        pmrl.record_state_machine_gait({"foot_radius_m": -1.0})


def test_robot_preset_walks_six_state_machine_steps_then_the_pattern():
    walker = pmrl.Walker(preset="robot")
    first = walker.reset(0)
    assert first.steps >= 6 and not first.done and first.time > 1.0
    result = walker.run_option([0.0])
    assert result.ticks > 0
    if not result.done:
        assert result.reward == pytest.approx(0.1)  # survival reward per half cycle
