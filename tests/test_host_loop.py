"""The host loop over a real loopback socket adds nothing but transport: against the lock-step
simulated robot it reproduces, bit for bit, the same controller run directly on pmrl.BipedSim."""

from __future__ import annotations

import numpy as np
from tests_support import LOCKSTEP, lockstep_robot, sim_robot

import pmrl
from pmrl.hardware import HostLoop

# Long enough for the nominal pattern to fall from the standing posture (about 3.4 s of
# simulated time since the touchdown debounce; lock-step runs it in about a second).
TICKS = 5000


def direct_run(ticks: int):
    """The reference: WalkingController driving BipedSim in-process, stopped at a fall."""
    sim = pmrl.BipedSim()
    controller = pmrl.WalkingController()
    angles, torques = [], []
    for _ in range(ticks):
        q, qd = sim.state()
        if q[1] < 0.38:
            break
        tau = controller.tick(
            sim.time, q[2:6], qd[2:6], sim.foot_contacts(), q[0:2], qd[0:2], sim.timestep
        )
        angles.append(q[2:6])
        torques.append(tau)
        sim.step(tau)
    return np.array(angles), np.array(torques), controller.phase, sim.state()


def test_lockstep_loop_equals_the_direct_run_bit_for_bit():
    with sim_robot(*LOCKSTEP) as (url, _):
        with lockstep_robot(url) as robot:
            robot.arm()
            controller = pmrl.WalkingController()
            loop = HostLoop(robot, controller)
            records = loop.run(TICKS, max_wall_s=60)
            stats = loop.stats()
    angles, torques, phase, _ = direct_run(TICKS)
    walked = [r for r in records if not r.fell]
    # The nominal human pattern falls from the standing posture within about a second (issue 4):
    # the comparison covers the whole trial up to the fall, which both detect on the same tick.
    assert 500 < len(walked) < TICKS and records[-1].fell
    assert len(walked) == len(torques)
    assert np.array_equal(np.array([r.frame.joint_angles for r in walked]), angles)
    assert np.array_equal(np.array([r.torques for r in walked]), torques)
    assert controller.phase == phase
    assert records[-1].torques == (0.0, 0.0, 0.0, 0.0)
    assert stats.ticks == len(records)
    assert stats.deadline_misses == 0 and stats.frames_rejected == 0
    latencies = np.array([r.host_latency_s for r in records])
    assert stats.latency_max_s == latencies.max() and stats.latency_p50_s == np.median(latencies)
    assert stats.overruns == np.count_nonzero(latencies > 1e-3)
    assert stats.wall_s > 0 and stats.achieved_rate_hz == (len(records) - 1) / stats.wall_s
    pairs = zip(records[:-1], records[1:], strict=True)
    assert all(later.frame.command_seq == earlier.command_seq for earlier, later in pairs)


def test_sections_are_reported_as_the_controller_crosses_them():
    with sim_robot(*LOCKSTEP, "--hanging") as (url, _):
        with lockstep_robot(url) as robot:
            robot.arm()
            controller = pmrl.WalkingController(period_s=0.9)
            records = HostLoop(robot, controller, fall_detector=None).run(1000, max_wall_s=60)
    crossed = [
        (i, r.section_crossed)
        for i, r in enumerate(records)
        if r.section_crossed is not None
    ]
    # Hanging, no touchdown resets the phase: it runs at ω = 2π/0.9 s from φ_reset = 0.7 rad,
    # so φ = π/2 after (π/2 − 0.7)/ω and 3π/2 half a period later.
    omega = 2 * np.pi / 0.9
    first = (np.pi / 2 - 0.7) / omega
    expected = [int(np.ceil(first * 1000 - 1e-9)) - 1, int(np.ceil((first + 0.45) * 1000)) - 1]
    assert [s for _, s in crossed] == [0, 1]
    assert all(abs(i - e) <= 1 for (i, _), e in zip(crossed, expected, strict=True))
