"""Plant throughput, side by side in one process: pmrl.BipedSim (Rapier, stepped in Rust by
``step_pd_many``) against the same five-link model in MuJoCo stepped in its C loop by
``mujoco.rollout`` on the same precomputed target sequence.

Both: dt = 1 ms, Table I masses/inertias/lengths and pmrl's documented centres of mass and
3 cm round feet, a planar robot (slide x, slide z, four hinges; no trunk pitch, as the boom),
position-type PD actuators with kp = 4 (hips) / 9 (knees) and kv = 0.1, single thread.

The "walker" row compares the whole simulated trial loop: pmrl.Walker.run_option (controller
tick, Rapier step, reward, touchdown and fall checks, in Rust; one Python call per half cycle)
over a 15 s walking trial, against MuJoCo's rollout of the same number of steps tracking the
desired angles that trial produced (MuJoCo's side has no controller, so it does less work).

Run: python benches/bench_mujoco.py [--steps 20000] [--repeats 5]
"""

import argparse
import os
import time

import mujoco
import numpy as np
from mujoco import rollout

import pmrl

KP = np.array([4.0, 9.0, 4.0, 9.0])
KV = 0.1


def mujoco_model(params: dict[str, float]) -> mujoco.MjModel:
    """The pmrl biped in MJCF. MuJoCo's z is pmrl's y. Hinge axes are chosen so that positive
    angles are flexion as in pmrl: hips about −y (foot forward), knees about +y."""
    p = params

    def inertia(link: str) -> str:
        value = p[f"{link}_inertia_kg_m2"]  # planar: only the axis about y matters
        return f"{value} {value} {value}"

    def leg(side: str) -> str:
        return f"""
      <body name="thigh_{side}">
        <joint name="hip_{side}" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 {-p["thigh_com_from_hip_m"]}" mass="{p["thigh_mass_kg"]}"
                  diaginertia="{inertia("thigh")}"/>
        <body name="shin_{side}" pos="0 0 {-p["thigh_length_m"]}">
          <joint name="knee_{side}" type="hinge" axis="0 1 0"/>
          <inertial pos="0 0 {-p["shin_com_from_knee_m"]}" mass="{p["shin_mass_kg"]}"
                    diaginertia="{inertia("shin")}"/>
          <geom name="foot_{side}" type="sphere" size="{p["foot_radius_m"]}"
                pos="0 0 {-p["shin_length_m"]}" contype="1" conaffinity="0"
                friction="{p["ground_friction"]} 0.005 0.0001"/>
        </body>
      </body>"""

    xml = f"""
<mujoco model="pmrl_biped">
  <option timestep="{p["timestep_s"]}" gravity="0 0 {-p["gravity_m_s2"]}"/>
  <worldbody>
    <geom name="floor" type="plane" size="50 1 0.1" contype="0" conaffinity="1"
          friction="{p["ground_friction"]} 0.005 0.0001"/>
    <body name="trunk">
      <joint name="boom_x" type="slide" axis="1 0 0"/>
      <joint name="boom_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 {p["trunk_com_above_hip_m"]}" mass="{p["trunk_mass_kg"]}"
                diaginertia="{inertia("trunk")}"/>
      {leg("L")}
      {leg("R")}
    </body>
  </worldbody>
  <actuator>
    <position joint="hip_L" kp="{KP[0]}" kv="{KV}"/>
    <position joint="knee_L" kp="{KP[1]}" kv="{KV}"/>
    <position joint="hip_R" kp="{KP[2]}" kv="{KV}"/>
    <position joint="knee_R" kp="{KP[3]}" kv="{KV}"/>
  </actuator>
</mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def targets_for(steps: int, q0: np.ndarray, scenario: str) -> np.ndarray:
    """Joint targets: hold the standing posture, or shuffle (hips ±0.1 rad in antiphase and
    knees ±0.15 rad at the gait frequency ω = 7 rad/s) so that feet roll, slip and lift."""
    standing = np.tile(q0[2:], (steps, 1))
    if scenario == "standing":
        return standing
    phase = 7.0 * 1e-3 * np.arange(steps)
    swing = np.stack(
        [0.1 * np.sin(phase), 0.15 * np.cos(phase), -0.1 * np.sin(phase), -0.15 * np.cos(phase)],
        axis=1,
    )
    return standing + swing


WALKING_OFFSET = (0.4, -0.2)  # a constant offset that walks the whole 15 s trial


def walker_trial(walker: pmrl.Walker, trace: bool = False) -> list:
    """One trial with the walking offset; the results of every option."""
    walker.reset(0)
    results = [walker.run_option(WALKING_OFFSET, trace=trace)]
    while not results[-1].done:
        results.append(walker.run_option(WALKING_OFFSET, trace=trace))
    return results


def best_rate(run, steps: int, repeats: int) -> float:
    """Steps per second of the fastest of `repeats` runs (the least disturbed by other load)."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return steps / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    sim = pmrl.BipedSim()
    q0, qd0 = sim.state()
    model = mujoco_model(sim.params)
    data = mujoco.MjData(model)
    data.qpos[:] = q0  # [x, z(height), hip_L, knee_L, hip_R, knee_R]: same order and signs
    data.qvel[:] = qd0
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    initial = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, initial, spec)

    print(f"mujoco {mujoco.__version__}, {args.steps} steps, best of {args.repeats}, 1 thread")
    # The machine may be shared: the load says how much the rates below are worth.
    print(f"load average (1, 5, 15 min) at the start: {os.getloadavg()}")
    print(f"{'scenario':10s} {'pmrl steps/s':>14s} {'mujoco steps/s':>15s} {'ratio':>7s}")
    for scenario in ("standing", "shuffling"):
        targets = targets_for(args.steps, q0, scenario)
        control = targets[None, :, :]

        def run_pmrl(targets=targets):
            sim.reset()
            sim.step_pd_many(targets, KP, KV)

        def run_mujoco(control=control):
            rollout.rollout(model, data, initial, control)

        run_mujoco()  # first call builds the thread pool and checks shapes
        pmrl_rate = best_rate(run_pmrl, args.steps, args.repeats)
        mujoco_rate = best_rate(run_mujoco, args.steps, args.repeats)
        ratio = pmrl_rate / mujoco_rate
        print(f"{scenario:10s} {pmrl_rate:14,.0f} {mujoco_rate:15,.0f} {ratio:7.2f}")
        sim.reset()
        final = sim.step_pd_many(targets, KP, KV)[-1]
        state, _ = rollout.rollout(model, data, initial, control)
        mujoco_hip = state[0, -1, 2]  # state = [time, qpos..., ...]; qpos[1] is the height
        print(f"{'':10s} final hip height: pmrl {final[1]:.4f} m, mujoco {mujoco_hip:.4f} m")

    walker = pmrl.Walker()
    traced = walker_trial(walker, trace=True)
    desired = np.vstack([r.trace.desired for r in traced])
    walker_steps = len(desired)
    walker_control = desired[None, :, :]

    def run_walker():
        walker_trial(walker)

    def run_mujoco_walker():
        rollout.rollout(model, data, initial, walker_control)

    pmrl_rate = best_rate(run_walker, walker_steps, args.repeats)
    mujoco_rate = best_rate(run_mujoco_walker, walker_steps, args.repeats)
    print(f"{'walker':10s} {pmrl_rate:14,.0f} {mujoco_rate:15,.0f} {pmrl_rate / mujoco_rate:7.2f}")
    print(f"{'':10s} ({walker_steps} steps: one 15 s trial, {len(traced)} options)")
    print(f"load average at the end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
