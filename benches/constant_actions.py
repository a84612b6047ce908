"""Constant actions from perturbed starts: how many of the robustness test's starts a fixed
via-point offset survives, and at which step the others fall (docs/deviations.md, issue 14).

The learner cannot act before the first Poincaré section; on the ``robot`` preset the state
machine drives the first six steps, so falls soon after its handover with every constant action
are the walker's, not the learned policy's.

Run: python benches/constant_actions.py [--preset robot] [--actions 0,0.08,0.1,0.12] [--starts 20]
[--set KEY=VALUE ...] (for ``sim`` give each action as hip:knee, e.g. --actions 0.5:0,0.4:-0.2;
``--set`` changes a walker key, e.g. ``--set state_machine_steps=10 --set phase_reset_rad=0.5``,
and ``--set initial_velocity_noise_m_s=0`` perturbs the angles only).
"""

import argparse

import pmrl


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="robot")
    parser.add_argument("--actions", default="0,0.08,0.1,0.12")
    parser.add_argument("--starts", type=int, default=20)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a walker key to change (a number or a string)")
    args = parser.parse_args()
    config = pmrl.load_config(args.preset)
    noise = {
        "initial_angle_noise_rad": config.trial.robust_angle_noise_rad,
        "initial_velocity_noise_m_s": config.trial.robust_velocity_noise_m_s,
    }
    walker = pmrl.Walker(config={**config.walker, **noise, **_walker_keys(args.set)})
    print(f"preset {args.preset}, {args.starts} starts, walker keys changed: {args.set or 'none'}")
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



def _walker_keys(pairs: list[str]) -> dict[str, object]:
    """``KEY=VALUE`` pairs as walker keys: a VALUE that reads as a number is one."""
    keys: dict[str, object] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep:
            raise SystemExit(f"--set {pair!r}: expected KEY=VALUE")
        try:
            keys[key] = int(text) if text.lstrip("-").isdigit() else float(text)
        except ValueError:
            keys[key] = text
    return keys


if __name__ == "__main__":
    main()
