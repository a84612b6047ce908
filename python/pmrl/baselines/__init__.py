"""The baselines of the sample-efficiency comparison (issue 12): CMA-ES (``pmrl[gym]`` plus the
``cma`` package) and stable-baselines3's SAC and PPO (``pmrl[baselines]``) on the Gymnasium
environments, and pmrl's own learner, all counted with the same trial recorder and success test.
``benches/baselines.py`` runs them and writes ``docs/baselines.md``.
"""
