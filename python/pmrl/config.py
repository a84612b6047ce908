"""The run configuration: one frozen :class:`Config` of sections, loaded from TOML presets.

A run is described by four sections: ``learner`` (:class:`~pmrl.LearnerConfig`), ``schedule``
(:class:`~pmrl.LinearDecaySigma`), ``trial`` (:class:`TrialConfig`) and ``walker``, a plain table
handed as is to the Rust walker (``pmrl.Walker(config=...)``), which validates its own keys. The
walker owns everything about a single trial: the robot, pattern, reward, the discount γ per tick
(``discount_per_step``) and the trial's limits (``time_limit_s``, ``step_limit``, the initial
``state_machine_steps``), so each of these has one home.

The presets ``sim`` (paper §III) and ``robot`` (§IV, run against the simulator) are TOML files
shipped inside the package (``pmrl/presets/*.toml``). Their ``walker`` tables hold only what
differs from the walker's defaults, which live in Rust (``pmrl.Walker.default_config()``;
docs/settings.md); ``robot``'s names the Rust preset it is (``preset = "robot"``), so no default
is written twice. :func:`load_config` starts from a preset and
applies a user's overrides, from a dict or a TOML file: any field may be overridden, and unknown or
ill-typed fields are rejected with a :class:`~pmrl.ConfigError` naming their dotted path.
:meth:`Config.to_toml` writes the resolved configuration, which :meth:`Config.from_toml` reads back
to an equal ``Config``.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import sys
from collections.abc import Mapping
from importlib import resources
from typing import Any

from pmrl import _toml
from pmrl._fields import ConfigError, coerce_fields, reject_unknown, require, setting
from pmrl.learner_config import LearnerConfig
from pmrl.schedules import LinearDecaySigma

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

PRESETS = ("sim", "robot", "paper")
"""Names of the presets shipped with the package: ``sim`` (§III, with the deviations of
docs/deviations.md), ``robot`` (§IV in simulation) and ``paper`` (§III with the paper's learner
constants and none of the deviations)."""


@dataclasses.dataclass(frozen=True)
class TrialConfig:
    """How a run is divided into trials (paper §III, §IV); when one trial ends is the walker's
    ``time_limit_s`` / ``step_limit``."""

    n_trials: int = setting(200, "number of trials in the run")
    seed: int = setting(0, "seed of the run: exploration noise and the walker's resets")
    evaluate_every: int = setting(
        5, "a greedy trial (σ = 0, no learning) after every this many trials; 0: after the last"
    )
    min_speed_m_s: float = setting(
        0.15,
        "success: the trial reaches its limit without a fall at a mean forward hip speed of at "
        "least this [m/s]",
    )
    robust_starts: int = setting(
        20, "greedy walks of the final policy from perturbed starts (walker reset seeds 0..N−1)"
    )
    robust_angle_noise_rad: float = setting(
        0.01, "start noise of those walks on every joint angle (walker initial_angle_noise_rad)"
    )
    robust_velocity_noise_m_s: float = setting(
        0.03, "start noise of those walks on the hip velocity (initial_velocity_noise_m_s)"
    )
    rollback_margin: float = setting(
        0.0,
        "policy rollback: the policy mean A(x) of the best successful greedy evaluation so far "
        "is kept, and restored when a later evaluation's return falls more than this fraction "
        "of |best| below the best (V and the maps keep learning); the final policy is the "
        "restored one. 0: off (the paper)",
    )
    success_scale_rate: float = setting(
        0.0,
        "exploration that follows success: once a greedy evaluation has succeeded, the factor "
        "on σ is multiplied by exp(rate·(s − success_scale_target)) after each exploratory "
        "trial (s = 1 for a success, 0 for a fall), within the learner's [sigma_scale_min, "
        "sigma_scale_max]; needs learner.sigma_learning_rate = 0. 0: off (the paper)",
    )
    success_scale_target: float = setting(
        0.2,
        "the exploratory trials' success rate that success_scale_rate steers σ to, in (0, 1); "
        "0.2 is Rechenberg's 1/5",
    )

    def __post_init__(self) -> None:
        coerce_fields(self)
        require(self.n_trials >= 1, "n_trials", self.n_trials, "an integer >= 1")
        require(self.seed >= 0, "seed", self.seed, "an integer >= 0")
        require(
            self.evaluate_every >= 0,
            "evaluate_every",
            self.evaluate_every,
            "an integer >= 0 (0: only after the last trial)",
        )
        require(
            math.isfinite(self.min_speed_m_s) and self.min_speed_m_s >= 0,
            "min_speed_m_s",
            self.min_speed_m_s,
            "a finite speed >= 0 m/s",
        )
        require(self.robust_starts >= 0, "robust_starts", self.robust_starts, "an integer >= 0")
        for name in (
            "robust_angle_noise_rad",
            "robust_velocity_noise_m_s",
            "rollback_margin",
            "success_scale_rate",
        ):
            value = getattr(self, name)
            require(math.isfinite(value) and value >= 0, name, value, "a finite number >= 0")
        require(
            self.rollback_margin == 0 or self.evaluate_every >= 1,
            "rollback_margin",
            self.rollback_margin,
            f"0 with evaluate_every = {self.evaluate_every} (a rollback needs greedy evaluations "
            "during the run)",
        )
        require(
            math.isfinite(self.success_scale_target) and 0 < self.success_scale_target < 1,
            "success_scale_target",
            self.success_scale_target,
            "a success rate in (0, 1)",
        )
        require(
            self.success_scale_rate == 0 or self.evaluate_every >= 1,
            "success_scale_rate",
            self.success_scale_rate,
            f"0 with evaluate_every = {self.evaluate_every} (the rule starts at the first "
            "successful greedy evaluation during the run)",
        )

    @staticmethod
    def complete_saved(data: Mapping[str, Any]) -> dict[str, Any]:
        """A saved ``[trial]`` table with each field added since it was written set to the
        value it ran with: no rollback, σ not following success."""
        earlier = {"rollback_margin": 0.0, "success_scale_rate": 0.0, "success_scale_target": 0.2}
        return {**earlier, **data}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrialConfig:
        """Build from a mapping of field names (a TOML ``[trial]`` table); unknown keys fail."""
        reject_unknown(cls, data)
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict, the inverse of :meth:`from_dict`."""
        return dataclasses.asdict(self)


_SECTIONS: dict[str, Any] = {
    "learner": LearnerConfig,
    "schedule": LinearDecaySigma,
    "trial": TrialConfig,
}


@dataclasses.dataclass(frozen=True)
class Config:
    """Everything a training run needs, as four sections (see the module docstring)."""

    learner: LearnerConfig = dataclasses.field(
        default_factory=LearnerConfig, metadata={"help": "value, policy and map learning"}
    )
    schedule: LinearDecaySigma = dataclasses.field(
        default_factory=LinearDecaySigma, metadata={"help": "exploration noise σ per trial"}
    )
    trial: TrialConfig = dataclasses.field(
        default_factory=TrialConfig, metadata={"help": "trial count, seed and trial limits"}
    )
    walker: dict[str, Any] = dataclasses.field(
        default_factory=dict, metadata={"help": "passed as is to pmrl.Walker(config=...)"}
    )

    def __post_init__(self) -> None:
        for name, section_type in _SECTIONS.items():
            value = getattr(self, name)
            if not isinstance(value, section_type):
                raise ConfigError(name, value, f"a {section_type.__name__}")
        object.__setattr__(self, "walker", _checked_table("walker", self.walker))
        if self.trial.success_scale_rate > 0 and self.learner.sigma_learning_rate > 0:
            raise ConfigError(
                "trial.success_scale_rate",
                self.trial.success_scale_rate,
                f"0 with learner.sigma_learning_rate = {self.learner.sigma_learning_rate} (one "
                "rule sets the factor on σ: the success rule or the learned one)",
            )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Config:
        """A ``Config`` from a complete nested mapping: every field of every section present
        (an absent ``walker`` table is an empty one)."""
        if not isinstance(data, Mapping):
            raise ConfigError("config", data, "a table of sections")
        known = (*_SECTIONS, "walker")
        for key in data:
            if key not in known:
                raise ConfigError(str(key), data[key], f"one of the sections {list(known)}")
        sections: dict[str, Any] = {}
        for name, section_type in _SECTIONS.items():
            table = data.get(name)
            if not isinstance(table, Mapping):
                raise ConfigError(name, table, "a table of fields")
            if section_type is LearnerConfig or section_type is TrialConfig:
                table = section_type.complete_saved(table)
            missing = [f.name for f in dataclasses.fields(section_type) if f.name not in table]
            if missing:
                raise ConfigError(f"{name}.{missing[0]}", None, "a value (the field is missing)")
            try:
                sections[name] = section_type.from_dict(table)
            except ConfigError as error:
                raise error.within(name) from None
        return cls(walker=data.get("walker", {}), **sections)

    def to_dict(self) -> dict[str, Any]:
        """The resolved configuration as plain nested data (lists, no tuples)."""
        return {
            "learner": self.learner.to_dict(),
            "schedule": self.schedule.to_dict(),
            "trial": self.trial.to_dict(),
            "walker": copy.deepcopy(self.walker),
        }

    def to_toml(self) -> str:
        """The resolved configuration as TOML; :meth:`from_toml` reads it back to an equal one."""
        return _toml.dumps(self.to_dict())

    @classmethod
    def from_toml(cls, text: str) -> Config:
        """The ``Config`` written by :meth:`to_toml` (a complete file, not an override)."""
        return cls.from_dict(tomllib.loads(text))


def load_config(
    preset: str = "sim",
    overrides: Mapping[str, Any] | str | os.PathLike[str] | None = None,
) -> Config:
    """A preset's configuration with ``overrides`` applied.

    ``overrides`` is a mapping, nested (``{"learner": {"policy_learning_rate": 0.1}}``) or with
    dotted keys (``{"learner.policy_learning_rate": 0.1}``), or the path of a TOML file with the
    same tables. Any field may be overridden; walker keys are merged into the preset's walker
    table (nested tables key by key) and checked later by the walker itself.
    """
    data = preset_dict(preset)
    if overrides is None:
        return Config.from_dict(data)
    if isinstance(overrides, (str, os.PathLike)):
        with open(overrides, "rb") as file:
            try:
                table: Mapping[str, Any] = tomllib.load(file)
            except tomllib.TOMLDecodeError as error:
                raise ValueError(f"config file {os.fspath(overrides)!r}: {error}") from None
    elif isinstance(overrides, Mapping):
        table = _nest_dotted(overrides)
    else:
        raise TypeError(f"overrides = {overrides!r}: expected a mapping, a TOML path or None")
    return Config.from_dict(_merged(data, table, ""))


def preset_dict(preset: str) -> dict[str, Any]:
    """The raw table of the shipped preset ``preset`` (one of :data:`PRESETS`)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: expected one of {list(PRESETS)}")
    text = resources.files("pmrl").joinpath("presets", f"{preset}.toml").read_text("utf-8")
    return tomllib.loads(text)


def _merged(base: Mapping[str, Any], override: Mapping[str, Any], path: str) -> dict[str, Any]:
    """``base`` with ``override`` laid over it; new keys are allowed only inside ``walker``."""
    merged = copy.deepcopy(dict(base))
    for key, value in override.items():
        dotted = f"{path}{key}"
        in_walker = dotted == "walker" or dotted.startswith("walker.")
        if key not in merged and not in_walker:
            raise ConfigError(dotted, value, _known_description(path, merged))
        if isinstance(merged.get(key), dict) and isinstance(value, Mapping):
            merged[key] = _merged(merged[key], value, f"{dotted}.")
        elif isinstance(merged.get(key), dict) and not in_walker:
            raise ConfigError(dotted, value, "a table of fields")
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _known_description(path: str, table: Mapping[str, Any]) -> str:
    kind = "a section" if not path else "a field"
    return f"{kind} of {path.rstrip('.') or 'the config'}: one of {sorted(table)}"


def _nest_dotted(overrides: Mapping[str, Any]) -> dict[str, Any]:
    nested: dict[str, Any] = {}
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise ConfigError(repr(key), value, "a string key")
        *parents, leaf = key.split(".")
        table = nested
        for part in parents:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                raise ConfigError(key, value, "no clash with a non-table override of its parent")
        if isinstance(value, Mapping) and isinstance(table.get(leaf), dict):
            table[leaf].update(_nest_dotted(value))
        else:
            table[leaf] = _nest_dotted(value) if isinstance(value, Mapping) else value
    return nested


def _checked_table(path: str, table: Any) -> dict[str, Any]:
    """A deep copy of ``table`` after checking it holds only TOML-writable values."""
    if not isinstance(table, Mapping):
        raise ConfigError(path, table, "a table")
    checked: dict[str, Any] = {}
    for key, value in table.items():
        if not isinstance(key, str):
            raise ConfigError(f"{path}.{key!r}", value, "a string key")
        checked[key] = _checked_value(f"{path}.{key}", value)
    return checked


def _checked_value(path: str, value: Any) -> Any:
    if isinstance(value, Mapping):
        return _checked_table(path, value)
    if isinstance(value, (list, tuple)):
        items = [_checked_value(f"{path}[{i}]", v) for i, v in enumerate(value)]
        if any(isinstance(item, dict) for item in items):
            raise ConfigError(path, value, "a list of plain values (arrays of tables unsupported)")
        return items
    if isinstance(value, (bool, int, float, str)):
        return value
    raise ConfigError(path, value, "a TOML value (string, number, bool, list or table)")
