"""Per-call cost of pmrl.WalkingController.tick from Python (the hardware walker's 1 kHz loop).

Run: python benches/controller_tick.py
"""

import time

import numpy as np

import pmrl


def main(ticks: int = 20_000) -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform(-0.5, 0.5, (ticks, 4)).tolist()
    velocities = rng.uniform(-3, 3, (ticks, 4)).tolist()
    controller = pmrl.WalkingController()
    start = time.perf_counter()
    for k in range(ticks):
        controller.tick(
            k * 1e-3, angles[k], velocities[k], (True, False), (0.0, 0.45), (0.3, 0.0), 1e-3
        )
        if controller.section_crossed is not None:
            controller.set_action(0.02, -0.05)
    elapsed = time.perf_counter() - start
    print(f"tick from Python (lists): {elapsed / ticks * 1e6:.2f} µs per call")


if __name__ == "__main__":
    main()
