"""Which action's exploration noise fells a learned gait: the final policy of a run, walked
greedily with σ-sized noise on every action, then on each action alone, without learning
(docs/deviations.md, round 3 of the learning study).

Run: python benches/action_noise.py RUN_DIR [--sigma 0.01] [--trials 10]
(RUN_DIR: a seed's run directory, e.g. runs/reproduce-sim-.../seed-7).
"""

import argparse

import numpy as np

import pmrl
from pmrl import _checkpoint
from pmrl.trainer import reset_seed, run_trial


class _NoisyGreedy:
    """The learner's policy mean plus σ·n on the actions in ``mask``; learns nothing."""

    def __init__(self, learner: pmrl.PoincareLearner, mask: np.ndarray) -> None:
        self.learner, self.mask, self.config = learner, mask, learner.config
        self.low = np.array(learner.config.action_low)
        self.high = np.array(learner.config.action_high)

    def act(self, x, sigma, rng):
        noise = rng.standard_normal(self.learner.n_actions) * self.mask
        mean = np.asarray(self.learner.policy_model.predict(np.asarray(x)))
        return np.clip(mean + sigma * noise, self.low, self.high)

    def greedy(self, x):
        return self.learner.greedy(x)

    def learn(self, transition):
        return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--sigma", type=float, default=0.01, help="noise σ [rad]")
    parser.add_argument("--trials", type=int, default=10)
    args = parser.parse_args()
    state = _checkpoint.load(args.run_dir)
    learner, config = state["learner"], pmrl.Config.from_dict(state["config"])
    walker = pmrl.Walker(config=config.walker)
    n = learner.n_actions
    masks = {"every action": np.ones(n)}
    if n > 1:
        masks.update({f"action {i} alone": np.eye(n)[i] for i in range(n)})
    print(f"{args.run_dir}: A(x0) = {learner.greedy(walker.reset(seed=0).x).round(3).tolist()}")
    for label, mask in masks.items():
        falls, distances = 0, []
        for k in range(args.trials):
            out = run_trial(walker, _NoisyGreedy(learner, mask), seed=reset_seed(1, 900 + k),
                            sigma=args.sigma, rng=np.random.default_rng(k),
                            min_speed_m_s=config.trial.min_speed_m_s)
            falls += out.fell
            distances.append(out.distance_m)
        print(f"noise on {label}: {falls} of {args.trials} fall, "
              f"median distance {np.median(distances):.2f} m")


if __name__ == "__main__":
    main()
