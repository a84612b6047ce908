"""Where a walker tick's time goes: ``perf record`` of the criterion walker bench
(``cargo bench -p biped_sim --bench walker``, ``walker/run_option``: resets and options as the
learner runs them), each sample charged to the first stage found walking its call stack from the
leaf up (allocation first, so that malloc, free and memset count as allocation wherever they are
called from, then the Rapier stages, the controller and our plant wrapper).

Needs Linux ``perf`` (Debian: ``apt-get install linux-perf``) and a bench binary with debug
symbols, which this script builds: ``CARGO_PROFILE_BENCH_DEBUG=true cargo bench --no-run``.

Run: python benches/profile_tick.py [--seconds 6] [--frequency 1000]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

STAGES = (
    (
        "allocation",
        r"\bmalloc\b|_int_malloc|_int_free|cfree|^free$|calloc|realloc|malloc_consolidate|"
        r"unlink_chunk|__memset|__memmove|__memcpy|allocate_from_iterator|raw_vec|RawVec|"
        r"alloc::alloc|mi_malloc|mi_free|_mi_|mi_heap",
    ),
    (
        "multibody forward dynamics",
        r"Multibody::(update_mass_matrix|update_acceleration|update_dynamics|fill_jacobians|"
        r"update_body_jacobians|free_velocity_energy_guard|inv_augmented_mass|update_inertias)|"
        r"nalgebra::linalg::lu|nalgebra::base::blas|gemm|MultibodyJoint::jacobian|IndexSequence",
    ),
    (
        "multibody kinematics",
        r"Multibody::(forward_kinematics|update_rigid_bodies)|MultibodyJoint::body_to_parent",
    ),
    ("narrow phase", r"narrow_phase|parry2d_f64::query|contact_manifold"),
    (
        "broad phase",
        r"broad_phase|parry2d_f64::partitioning|compute_aabb|compute_collision_aabb|"
        r"update_moved_collider_aabbs",
    ),
    ("CCD", r"ccd_solver|CCDSolver"),
    ("islands", r"IslandManager|island_manager"),
    (
        "integrator",
        r"advance_to_final_positions|Multibody::(integrate|update_velocities)|integrate|"
        r"interpolate_velocity|update_world_mass_properties",
    ),
    (
        "constraint solver",
        r"staged_island_solver|contact_constraint|joint_constraint|solver::|SolverBodies|"
        r"interaction_groups|reset_buffer",
    ),
    ("Rapier pipeline, other", r"rapier2d_f64"),
    (
        "controller and reward",
        r"biped_sim::(controller|minjerk|pattern|oscillator|pd|stance|modulation|walker::reward)"
        r"|sincos|__cos|__sin|hypot",
    ),
    ("plant wrapper (torques, state, checks)", r"biped_sim::plant"),
    ("walker loop", r"biped_sim::walker"),
)
"""Stages in the order a sample's frames are tested against them (first match wins)."""


def bench_binary() -> Path:
    """Builds the walker bench with debug symbols and returns its executable."""
    env = {**os.environ, "CARGO_PROFILE_BENCH_DEBUG": "true"}
    out = subprocess.run(
        ["cargo", "bench", "-p", "biped_sim", "--bench", "walker", "--no-run",
         "--message-format=json"],
        cwd=ROOT, env=env, check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message["target"]["name"] == "walker":
            return Path(message["executable"])
    raise RuntimeError("cargo built no walker bench")


def stage_of(frames: list[str]) -> str:
    for frame in frames:
        for name, pattern in STAGES:
            if re.search(pattern, frame):
                return name
    return "other"


def breakdown(script: str) -> tuple[collections.Counter[str], int]:
    """Samples per stage from ``perf script`` output, counting only the walker's own calls."""
    counts: collections.Counter[str] = collections.Counter()
    for block in script.split("\n\n"):
        lines = block.strip().splitlines()
        frames = [line.strip().partition(" ")[2] for line in lines[1:]]
        if any("Walker::run" in f or "Walker::reset" in f for f in frames):
            counts[stage_of(frames)] += 1
    return counts, sum(counts.values())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=6.0)
    parser.add_argument("--frequency", type=int, default=1000)
    args = parser.parse_args()
    binary = bench_binary()
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "perf.data"
        subprocess.run(
            ["perf", "record", "-q", "-F", str(args.frequency), "--call-graph", "dwarf,16384",
             "-o", str(data), str(binary), "--bench", "--profile-time", str(args.seconds),
             "walker/run_option$"],
            cwd=tmp, check=True, capture_output=True,
        )
        script = subprocess.run(
            ["perf", "script", "-i", str(data), "-F", "comm,tid,time,ip,sym", "--no-inline"],
            check=True, capture_output=True, text=True,
        ).stdout
    counts, total = breakdown(script)
    print(f"{'stage':40s} {'share':>7s}   ({total} samples)")
    for name, samples in counts.most_common():
        print(f"{name:40s} {100 * samples / total:6.1f} %")


if __name__ == "__main__":
    main()
