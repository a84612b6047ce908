"""Constant actions from perturbed starts: how many of the robustness test's starts a fixed
via-point offset survives, and at which step the others fall (docs/deviations.md, issue 14).

The learner cannot act before the first Poincaré section; on the ``robot`` preset the state
machine drives the first six steps, so falls soon after its handover with every constant action
are the walker's, not the learned policy's.

Run: python benches/constant_actions.py [--preset robot] [--actions 0,0.08,0.1,0.12] [--starts 20]
(for ``sim`` give each action as hip:knee, e.g. --actions 0.5:0,0.4:-0.2).
"""

import argparse

import pmrl


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="robot")
    parser.add_argument("--actions", default="0,0.08,0.1,0.12")
    parser.add_argument("--starts", type=int, default=20)
    args = parser.parse_args()
    config = pmrl.load_config(args.preset)
    noise = {
        "initial_angle_noise_rad": config.trial.robust_angle_noise_rad,
        "initial_velocity_noise_m_s": config.trial.robust_velocity_noise_m_s,
    }
    walker = pmrl.Walker(config={**config.walker, **noise})
    print(f"preset {args.preset}, {args.starts} starts with noise {noise}")
    for text in args.actions.split(","):
        action = [float(v) for v in text.split(":")]
        fall_steps = []
        for seed in range(args.starts):
            result = walker.reset(seed=seed)
            while not (result.fell or result.timed_out):
                result = walker.run_option(action)
            if result.fell:
                fall_steps.append(result.steps)
        print(f"u = {action}: {len(fall_steps)} of {args.starts} fall, at steps {fall_steps}")


if __name__ == "__main__":
    main()
