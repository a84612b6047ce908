"""What a robot is: its geometry and its limits, from the robot's own description.

A :class:`RobotDescription` is what a :class:`~pmrl.hardware.robot.Robot` provides
(:attr:`Robot.description`): the link lengths the trial engine's section state (d, ḋ) and the
figures need, the fall height, and the limits :class:`~pmrl.hardware.safe_robot.SafeRobot`
enforces. A real robot reads its own file (:meth:`RobotDescription.load`, TOML, see
``docs/hardware.md``); the simulated robot builds its description from the plant it simulates
(:meth:`RobotDescription.simulated`). The hardware walker's :class:`pmrl.TrialEngine` takes
its geometry from the description (:func:`engine_table`), never the other way round.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from collections.abc import Mapping
from typing import Any

from pmrl import _toml
from pmrl._core import BipedSim, Walker
from pmrl.hardware.safety import RobotLimits

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

SIMULATED_TORQUE_LIMIT_N_M = 8.0
"""The simulated robot's torque limit per joint, N·m: its walking torques stay below 3 N·m
under the paper's PD gains, so the limit leaves a margin and still stops a runaway."""

ENGINE_KEYS = {
    "thigh_length_m": "plant.thigh_length_m",
    "shin_length_m": "plant.shin_length_m",
    "right_shin_extra_length_m": "plant.boom_right_shin_extra_length_m",
    "foot_radius_m": "plant.foot_radius_m",
    "trunk_length_m": "plant.trunk_length_m",
    "fall_height_m": "fall_height_m",
    "control_period_s": "plant.timestep_s",
}
"""Each field of a description the trial engine needs → the walker key it sets there: the
geometry of the section state (d, ḋ), the fall height, and the control tick."""


@dataclasses.dataclass(frozen=True)
class RobotDescription:
    """A boom-mounted five-link biped: link lengths (m), fall height (m), joint and torque
    limits, and its control period (s). Lengths as in ``docs/hardware.md``: a link hangs from
    its upper joint, the thigh from the hip, the shin from the knee to the foot's centre."""

    thigh_length_m: float
    """Hip to knee, m (both legs)."""
    shin_length_m: float
    """Knee to the foot circle's centre, m (the left leg; the right adds the next field)."""
    right_shin_extra_length_m: float
    """Extra length of the right shin, m (the boom's asymmetry, positive: right leg longer)."""
    foot_radius_m: float
    """Radius of the round foot, m."""
    trunk_length_m: float
    """Trunk above the hip, m (drawn in figures only)."""
    fall_height_m: float
    """The trial ends with a fall when the hip is below this height, m."""
    limits: RobotLimits
    """Torque and joint-angle limits, enforced by :class:`~pmrl.hardware.safe_robot.SafeRobot`."""
    control_period_s: float = 0.001
    """One control tick, s: the robot sends one sensor frame per tick."""

    def __post_init__(self) -> None:
        for name in ("thigh_length_m", "shin_length_m", "foot_radius_m", "fall_height_m",
                     "control_period_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a finite value > 0")
        for name in ("right_shin_extra_length_m", "trunk_length_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{name} = {value!r}: expected a finite value")
        if self.shin_length_m + self.right_shin_extra_length_m <= 0:
            raise ValueError(f"right_shin_extra_length_m = {self.right_shin_extra_length_m!r}: "
                             "expected a right shin longer than 0 m")
        if not isinstance(self.limits, RobotLimits):
            raise TypeError(f"limits = {self.limits!r}: expected a RobotLimits")

    @staticmethod
    def simulated(
        plant_params: Mapping[str, float] | None = None,
        *,
        torque_limit_n_m: float = SIMULATED_TORQUE_LIMIT_N_M,
        fall_height_m: float | None = None,
    ) -> RobotDescription:
        """The simulated robot's description, from its plant (:class:`pmrl.BipedSim` with the
        overrides ``plant_params``): its link lengths and joint stops, ``torque_limit_n_m`` on
        every joint (the simulated firmware's clip) and ``fall_height_m`` (None: the walker's
        default, §II-D's 0.38 m)."""
        if fall_height_m is None:
            fall_height_m = float(Walker.default_config()["fall_height_m"])
        params = BipedSim(dict(plant_params) if plant_params else None).params
        low = (params["hip_min_rad"], params["knee_min_rad"]) * 2
        high = (params["hip_max_rad"], params["knee_max_rad"]) * 2
        return RobotDescription(
            thigh_length_m=params["thigh_length_m"],
            shin_length_m=params["shin_length_m"],
            right_shin_extra_length_m=params["boom_right_shin_extra_length_m"],
            foot_radius_m=params["foot_radius_m"],
            trunk_length_m=params["trunk_length_m"],
            fall_height_m=fall_height_m,
            limits=RobotLimits((torque_limit_n_m,) * 4, low, high),  # type: ignore[arg-type]
            control_period_s=params["timestep_s"],
        )

    @staticmethod
    def of_walker(walker: Mapping[str, Any]) -> RobotDescription:
        """The simulated robot a walker table (``pmrl.Walker`` keys) simulates: its ``plant.*``
        keys and ``fall_height_m``; what ``pmrl sim-robot --start PRESET`` serves."""
        table = {**Walker.default_config(), **walker}
        plant = {k.removeprefix("plant."): float(v) for k, v in table.items()
                 if k.startswith("plant.")}
        return RobotDescription.simulated(plant, fall_height_m=float(table["fall_height_m"]))

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> RobotDescription:
        """The description of a TOML table: the fields above, ``[limits]`` a table of
        :class:`RobotLimits`' fields. An unknown or missing key raises ValueError."""
        fields = {f.name for f in dataclasses.fields(RobotDescription)}
        unknown = sorted(set(data) - fields)
        if unknown:
            raise ValueError(
                f"robot description: unknown keys {unknown}; expected {sorted(fields)}")
        values = dict(data)
        limits = values.get("limits")
        if not isinstance(limits, Mapping):
            raise ValueError(f"robot description: limits = {limits!r}: expected a [limits] table")
        limit_fields = {f.name for f in dataclasses.fields(RobotLimits)}
        if set(limits) != limit_fields:
            raise ValueError(f"robot description: [limits] has keys {sorted(limits)}; expected "
                             f"{sorted(limit_fields)}")
        values["limits"] = RobotLimits(**{k: tuple(v) for k, v in limits.items()})
        try:
            return RobotDescription(**values)
        except TypeError as error:
            raise ValueError(f"robot description: {error}") from None

    @staticmethod
    def load(path: str | os.PathLike[str]) -> RobotDescription:
        """The description in the TOML file ``path`` (see :meth:`from_dict`)."""
        with open(path, "rb") as file:
            return RobotDescription.from_dict(tomllib.load(file))

    def to_toml(self) -> str:
        """The description as TOML; :meth:`load` reads it back to an equal one."""
        data = dataclasses.asdict(self)
        data["limits"] = {k: list(v) for k, v in data["limits"].items()}
        return _toml.dumps(data)

    def walker_overrides(self) -> dict[str, float]:
        """The walker keys this description sets (:data:`ENGINE_KEYS`)."""
        return {key: float(getattr(self, field)) for field, key in ENGINE_KEYS.items()}


def engine_table(walker: Mapping[str, Any], description: RobotDescription) -> dict[str, Any]:
    """The walker table ``walker`` with the robot's geometry, fall height and control tick from
    ``description``: what the hardware walker's :class:`pmrl.TrialEngine` is built from."""
    return {**walker, **description.walker_overrides()}


def geometry_mismatch(config: Mapping[str, Any], description: RobotDescription) -> list[str]:
    """The walker keys of ``config`` (a resolved engine configuration) that differ from
    ``description``'s, as ``"key = engine value, robot value"`` lines; empty if none."""
    return [f"{key} = {config[key]!r}, robot {value!r}"
            for key, value in description.walker_overrides().items() if config[key] != value]
