"""Run configuration: presets, overrides from dicts and TOML files, validation, round trips."""

import dataclasses
import math
import pickle
from importlib import resources
from pathlib import Path

import pytest

import pmrl
from pmrl import (
    PRESETS,
    Config,
    ConfigError,
    LearnerConfig,
    LinearDecaySigma,
    TrialConfig,
    load_config,
)
from pmrl.config import preset_dict


def test_sim_preset_is_the_paper_section_iii_with_the_documented_deviations() -> None:
    config = load_config("sim")
    # docs/deviations.md: the paper's settings do not learn on this walker; these three do, and
    # the policy stops learning at the σ floor (round 7 of the learning study).
    assert config.learner == dataclasses.replace(
        LearnerConfig(),
        map_metric=(2500.0, 225.0, 4.0, 4.0),
        policy_learning_rate=5.0,
        action_low=(-0.6, -0.6),
        action_high=(0.6, 0.6),
        policy_freeze_sigma=0.01,  # the schedule's floor: round 7 of the learning study
    )
    assert config.learner.policy_freeze_sigma == config.schedule.floor
    assert LearnerConfig().map_metric == (2500.0, 225.0, 1600.0, 1600.0)
    assert LearnerConfig().policy_learning_rate == 0.2
    assert config.learner.value_metric == (2500.0, 90.0)
    assert config.learner.grid_counts == (20, 20)
    assert config.learner.a_min == math.exp(-0.5)
    assert config.learner.value_learning_rate == 0.2
    assert config.learner.n_actions == 2
    assert config.schedule == LinearDecaySigma.for_sim()
    # The paper keeps no policy: the rollback is round 5 of the learning study (docs/deviations.md).
    assert config.trial == TrialConfig(
        n_trials=200, seed=0, evaluate_every=5, min_speed_m_s=0.15, rollback_margin=0.1
    )
    assert TrialConfig().rollback_margin == 0.0
    assert config.walker == {}, "the walker's defaults are the paper's simulation"
    walker = pmrl.Walker(config=config.walker).config
    assert (walker["period_s"], walker["phase_reset_rad"]) == (0.9, 0.7)
    assert (walker["reward"], walker["pattern"], walker["action"]) == (
        "velocity_cost", "human", "hip_knee"
    )
    assert (walker["discount_per_step"], walker["time_limit_s"]) == (0.9995, 15.0)
    assert (walker["step_limit"], walker["state_machine_steps"]) == (0, 0)


def test_paper_preset_is_section_iii_with_every_learner_constant_of_the_paper() -> None:
    paper, sim = load_config("paper"), load_config("sim")
    assert paper.learner == LearnerConfig()
    assert paper.learner.map_metric == (2500.0, 225.0, 1600.0, 1600.0)
    assert paper.learner.policy_learning_rate == 0.2
    assert paper.learner.policy_gradient == "value"
    assert paper.trial == dataclasses.replace(sim.trial, rollback_margin=0.0)
    assert (paper.schedule, paper.walker) == (sim.schedule, sim.walker)


def test_robot_preset_is_the_paper_section_iv() -> None:
    config = load_config("robot")
    assert config.learner.map_metric == (2500.0, 90.0, 4.0)  # §IV: 1600 (docs/deviations.md)
    assert config.learner.policy_learning_rate == 5.0  # paper 0.2 (docs/deviations.md)
    assert (config.learner.action_low, config.learner.action_high) == ((-0.3,), (0.6,))
    assert config.learner.n_actions == 1
    assert config.learner.policy_metric == (2500.0, 90.0)
    assert config.schedule == LinearDecaySigma.for_robot()
    assert (config.trial.n_trials, config.trial.rollback_margin) == (100, 0.1)
    assert config.learner.policy_freeze_sigma == config.schedule.floor == 0.01  # round 7
    # The robot protocol is declared in Rust; the preset changes only the reward (eq. 12 instead
    # of §IV's survival reward, docs/deviations.md).
    assert config.walker == {"preset": "robot", "reward": "velocity_cost"}
    walker = pmrl.Walker(config=config.walker).config
    assert walker["step_limit"] == 30
    assert walker["state_machine_steps"] == 6
    assert walker["period_s"] == 0.84
    assert walker["phase_reset_rad"] == 0.3
    assert walker["reward"] == "velocity_cost"
    assert pmrl.Walker.default_config("robot")["reward"] == "survival"
    assert (walker["pattern"], walker["action"]) == ("state_machine", "knee")


def test_presets_ship_inside_the_package() -> None:
    for name in PRESETS:
        assert resources.files("pmrl").joinpath("presets", f"{name}.toml").is_file()
    with pytest.raises(ValueError, match="preset = 'walk'"):
        load_config("walk")


def test_the_discount_and_the_trial_limits_have_one_home_the_walker() -> None:
    for preset in PRESETS:
        config = load_config(preset, {"walker.discount_per_step": 0.99})
        assert config.walker["discount_per_step"] == 0.99
        walker = pmrl.Walker(config=config.walker).config
        assert walker["discount_per_step"] == 0.99
        assert {"time_limit_s", "step_limit", "state_machine_steps"} <= set(walker)
    learner_fields = {f.name for f in dataclasses.fields(LearnerConfig)}
    trial_fields = {f.name for f in dataclasses.fields(TrialConfig)}
    assert not {name for name in learner_fields | trial_fields if "discount" in name}
    assert trial_fields == {
        "n_trials",
        "seed",
        "evaluate_every",
        "min_speed_m_s",
        "robust_starts",
        "robust_angle_noise_rad",
        "robust_velocity_noise_m_s",
        "rollback_margin",
        "success_scale_rate",
        "success_scale_target",
    }


def test_dict_overrides_nested_and_dotted() -> None:
    nested = load_config(
        "sim", {"learner": {"policy_learning_rate": 0.1}, "trial": {"seed": 7, "n_trials": 3}}
    )
    dotted = load_config(
        "sim", {"learner.policy_learning_rate": 0.1, "trial.seed": 7, "trial.n_trials": 3}
    )
    assert nested == dotted
    assert nested.learner.policy_learning_rate == 0.1
    assert nested.learner.value_learning_rate == 0.2
    assert (nested.trial.seed, nested.trial.n_trials) == (7, 3)


def test_toml_file_overrides(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(
        "[learner]\naction_low = [-0.5, -0.4]\naction_high = [0.5, 0.4]\n"
        "[schedule]\ndecay_trials = 80\n"
        "[walker]\nperiod_s = 1.0\nfoot_radius_m = 0.02\n"
    )
    config = load_config("sim", path)
    assert config.learner.action_low == (-0.5, -0.4)
    assert config.schedule == LinearDecaySigma(0.1, 80, 0.01)
    assert config.walker["period_s"] == 1.0
    assert config.walker["foot_radius_m"] == 0.02
    assert config.walker == {"period_s": 1.0, "foot_radius_m": 0.02}, "the rest is the default"
    assert load_config("sim", str(path)) == config


def test_integers_are_accepted_where_floats_are_meant() -> None:
    config = load_config("sim", {"learner.value_metric": [2500, 90]})
    assert config.learner.value_metric == (2500.0, 90.0)
    assert all(isinstance(v, float) for v in config.learner.value_metric)
    assert config == load_config("sim")


@pytest.mark.parametrize(
    ("overrides", "path"),
    [
        ({"learner": {"beta": 0.2}}, "learner.beta"),
        ({"trial.max_seconds": 3}, "trial.max_seconds"),
        ({"optimizer": {"lr": 1}}, "optimizer"),
        ({"learner.value_metric": [2500.0, "ninety"]}, r"learner.value_metric\[1\]"),
        ({"learner.value_metric": 2500.0}, "learner.value_metric"),
        ({"learner": 3}, "learner"),
        ({"trial.n_trials": 10.5}, "trial.n_trials"),
        ({"trial.n_trials": "200"}, "trial.n_trials"),
        ({"trial.seed": True}, "trial.seed"),
        ({"schedule.floor": "small"}, "schedule.floor"),
        ({"walker": {"bad": {1, 2}}}, "walker.bad"),
        ({"walker": 3}, "walker"),
        ({"walker.gains": [{"k": 1}]}, "walker.gains"),
    ],
)
def test_unknown_or_ill_typed_fields_are_named(overrides: dict, path: str) -> None:
    with pytest.raises(ConfigError, match=rf"^{path} = "):
        load_config("sim", overrides)


def test_ill_typed_field_in_a_toml_file_is_named(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[trial]\nn_trials = "thirty"\n')
    with pytest.raises(ConfigError, match=r"^trial\.n_trials = 'thirty': expected an integer"):
        load_config("robot", path)
    path.write_text("[learner\n")
    with pytest.raises(ValueError, match="bad.toml"):
        load_config("robot", path)


@pytest.mark.parametrize(
    ("overrides", "path"),
    [
        ({"learner.forgetting": 1.5}, "learner.forgetting"),
        ({"learner.a_min": 1.0}, "learner.a_min"),
        ({"learner.p0": 0.0}, "learner.p0"),
        ({"learner.policy_p0": -1.0}, "learner.policy_p0"),
        ({"learner.update_cutoff": -0.1}, "learner.update_cutoff"),
        ({"learner.value_learning_rate": 0.0}, "learner.value_learning_rate"),
        ({"learner.policy_learning_rate": -1.0}, "learner.policy_learning_rate"),
        ({"learner.policy_td_rate": float("nan")}, "learner.policy_td_rate"),
        ({"learner.policy_freeze_sigma": -0.01}, "learner.policy_freeze_sigma"),
        ({"learner.grid_counts": [20, 0]}, "learner.grid_counts"),
        ({"learner.grid_counts": [20, 20, 20]}, "learner.grid_counts"),
        ({"learner.state_high": [0.2, -2.0]}, "learner.state_high"),
        ({"learner.value_metric": [2500.0, -1.0]}, "learner.value_metric"),
        ({"learner.map_metric": [2500.0, 90.0, 1600.0]}, "learner.map_metric"),
        ({"learner.action_high": [0.3]}, "learner.action_high"),
        ({"learner.action_high": [0.3, -0.7]}, "learner.action_high"),
        ({"learner.initial_action": [0.1]}, "learner.initial_action"),
        ({"learner.initial_action": [0.7, 0.0]}, "learner.initial_action"),
        ({"learner.action_low": [], "learner.action_high": []}, "learner.action_low"),
        ({"trial.n_trials": 0}, "trial.n_trials"),
        ({"trial.seed": -1}, "trial.seed"),
        ({"trial.evaluate_every": -1}, "trial.evaluate_every"),
        ({"trial.rollback_margin": -0.1}, "trial.rollback_margin"),
        ({"trial.rollback_margin": float("inf")}, "trial.rollback_margin"),
        ({"trial.rollback_margin": 0.1, "trial.evaluate_every": 0}, "trial.rollback_margin"),
        ({"trial.success_scale_rate": -0.2}, "trial.success_scale_rate"),
        ({"trial.success_scale_rate": float("nan")}, "trial.success_scale_rate"),
        (
            {
                "trial.success_scale_rate": 0.2,
                "trial.evaluate_every": 0,
                "trial.rollback_margin": 0,
            },
            "trial.success_scale_rate",
        ),
        ({"trial.success_scale_target": 0.0}, "trial.success_scale_target"),
        ({"trial.success_scale_target": 1.0}, "trial.success_scale_target"),
        (
            {"trial.success_scale_rate": 0.2, "learner.sigma_learning_rate": 0.02},
            "trial.success_scale_rate",
        ),
    ],
)
def test_out_of_range_values_are_named(overrides: dict, path: str) -> None:
    with pytest.raises(ConfigError, match=rf"^{path} = .*: expected ") as error:
        load_config("sim", overrides)
    assert error.value.field == path


@pytest.mark.parametrize("preset", PRESETS)
def test_resolved_config_round_trips_through_toml(preset: str, tmp_path: Path) -> None:
    config = load_config(
        preset, {"learner.a_min": 0.1 + 0.2, "walker.nested": {"list": [1, 2.5], "flag": True}}
    )
    text = config.to_toml()
    assert Config.from_toml(text) == config
    assert Config.from_dict(config.to_dict()) == config
    path = tmp_path / "config.toml"
    path.write_text(text)
    assert load_config(preset, path) == config
    assert pickle.loads(pickle.dumps(config)) == config


def test_presets_files_are_complete_configs() -> None:
    for name in PRESETS:
        assert Config.from_dict(preset_dict(name)).to_dict() == preset_dict(name)


def test_from_dict_requires_every_field() -> None:
    data = load_config("sim").to_dict()
    del data["trial"]["seed"]
    with pytest.raises(ConfigError, match=r"^trial\.seed = None: expected a value"):
        Config.from_dict(data)
    data = load_config("sim").to_dict()
    del data["schedule"]
    with pytest.raises(ConfigError, match="^schedule = None"):
        Config.from_dict(data)


def test_config_sections_are_type_checked() -> None:
    with pytest.raises(ConfigError, match="^learner = "):
        Config(learner={"p0": 1.0})  # type: ignore[arg-type]


def test_config_is_frozen_and_walker_is_copied() -> None:
    walker = {"period_s": 0.9}
    config = Config(walker=walker)
    walker["period_s"] = 2.0
    assert config.walker["period_s"] == 0.9
    with pytest.raises(AttributeError):
        config.learner = LearnerConfig()  # type: ignore[misc]


def test_every_field_has_help_text() -> None:
    from pmrl._fields import field_help

    for section in (LearnerConfig, LinearDecaySigma, TrialConfig, Config):
        assert all(text.strip() for text in field_help(section).values()), section


@pytest.mark.parametrize(
    ("preset", "walker_preset", "changed"),
    [("sim", "simulation", {}), ("robot", "robot", {"reward": "velocity_cost"})],
)
def test_preset_walker_tables_resolve_to_the_walkers_own_presets(
    preset: str, walker_preset: str, changed: dict[str, str]
) -> None:
    """A preset is its walker preset with only the keys it changes (robot: the reward)."""
    resolved = pmrl.Walker(config=load_config(preset).walker).config
    assert resolved == {**pmrl.Walker.default_config(walker_preset), **changed}


def test_a_saved_config_from_before_the_later_learner_settings_loads_as_it_learned() -> None:
    """A run directory's config written before map_forgetting and the σ settings existed: each
    comes back at the value the run learned with (the maps at the run's own λ)."""
    saved = load_config("sim").to_dict()
    saved["learner"]["forgetting"] = 0.99
    for name in ("map_forgetting", "policy_trust_region", "sigma_learning_rate",
                 "sigma_scale_min", "sigma_scale_max", "policy_rate_sigma_ref", "policy_td_rate",
                 "policy_p0", "initial_action", "policy_freeze_sigma"):
        del saved["learner"][name]
    learner = Config.from_dict(saved).learner
    assert (learner.map_forgetting, learner.sigma_learning_rate) == (0.99, 0.0)
    assert (learner.policy_trust_region, learner.policy_rate_sigma_ref) == (0.0, 0.0)
    assert (learner.policy_td_rate, learner.policy_p0) == (0.0, learner.p0)
    assert (learner.initial_action, learner.policy_freeze_sigma) == ((), 0.0)


def test_a_saved_config_from_before_the_rollback_runs_without_one() -> None:
    saved = load_config("sim").to_dict()
    del saved["trial"]["rollback_margin"]
    assert Config.from_dict(saved).trial.rollback_margin == 0.0


def test_a_saved_config_from_before_the_success_rule_explores_by_the_schedule() -> None:
    saved = load_config("sim").to_dict()
    del saved["trial"]["success_scale_rate"], saved["trial"]["success_scale_target"]
    assert Config.from_dict(saved).trial == load_config("sim").trial


def test_the_warm_start_example_is_the_sim_preset_with_three_learner_keys_and_no_rollback() -> None:
    """examples/warm_start.toml (docs/deviations.md, round 4) changes only what it says."""
    path = Path(__file__).parent.parent / "examples" / "warm_start.toml"
    warm, sim = load_config("sim", path), load_config("sim")
    assert warm.learner == dataclasses.replace(
        sim.learner,
        initial_action=(0.5, 0.0),
        policy_gradient="value_cost",
        policy_trust_region=0.1,
    )
    assert warm.trial == dataclasses.replace(sim.trial, rollback_margin=0.0)
    assert (warm.walker, warm.schedule) == (sim.walker, sim.schedule)


def test_the_cost_gradient_example_is_the_sim_preset_with_four_learner_keys() -> None:
    """examples/cost_gradient.toml (docs/deviations.md, round 5) changes only what it says."""
    path = Path(__file__).parent.parent / "examples" / "cost_gradient.toml"
    variant, sim = load_config("sim", path), load_config("sim")
    assert variant.learner == dataclasses.replace(
        sim.learner,
        policy_gradient="value_cost",
        sigma_learning_rate=0.02,
        policy_rate_sigma_ref=0.11,
        map_forgetting=1.0,
    )
    assert (variant.trial, variant.schedule) == (sim.trial, sim.schedule)
    assert variant.walker == sim.walker
