"""Type stubs for the native module ``pmrl._core`` (kept honest by ``mypy.stubtest``)."""

from os import PathLike
from typing import Literal, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "MinJerk",
    "detect_via_points",
    "NominalPattern",
    "WalkingController",
]

__version__: str

_Floats = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

@final
class MinJerk:
    def __new__(
        cls, times: _ArrayLike, values: _ArrayLike, *, period: float | None = None
    ) -> MinJerk: ...
    @overload
    def __call__(self, t: float, deriv: int = 0) -> float: ...
    @overload
    def __call__(self, t: _ArrayLike, deriv: int = 0) -> float | _Floats: ...
    @property
    def times(self) -> _Floats: ...
    @property
    def values(self) -> _Floats: ...
    @property
    def period(self) -> float | None: ...
    def jerk_integral(self) -> float: ...

def detect_via_points(
    t: _ArrayLike, y: _ArrayLike, *, tol: float, period: float | None = None
) -> tuple[_Floats, _Floats]: ...

@final
class NominalPattern:
    @staticmethod
    def human(scale: float = ..., *, tolerance: float = ...) -> NominalPattern: ...
    @staticmethod
    def from_csv(
        path: str | PathLike[str],
        *,
        hip_column: str = "hip_mean",
        knee_column: str = "knee_mean",
        degrees: bool = True,
        scale: float = 1.0,
        tolerance: float = ...,
    ) -> NominalPattern: ...
    @staticmethod
    def from_samples(
        phases: _ArrayLike, hip: _ArrayLike, knee: _ArrayLike, *, tolerance: float = ...
    ) -> NominalPattern: ...
    def with_selection(self, hip: list[int], knee: list[int]) -> NominalPattern: ...
    @property
    def hip(self) -> MinJerk: ...
    @property
    def knee(self) -> MinJerk: ...
    def via_points(self, joint: Literal["hip", "knee"]) -> tuple[_Floats, _Floats]: ...
    def selected(self, joint: Literal["hip", "knee"]) -> list[int]: ...
    def modulated_via_points(
        self, joint: Literal["hip", "knee"], offset: float
    ) -> tuple[_Floats, _Floats]: ...
    def desired(self, phase: _ArrayLike, deriv: int = 0) -> _Floats: ...

@final
class WalkingController:
    def __new__(
        cls,
        pattern: NominalPattern | None = None,
        *,
        period: float = 0.9,
        reset_phase: float = 0.7,
        position_gain: float = 4.0,
        stance_knee_position_gain: float = 9.0,
        velocity_gain: float = 0.1,
        torque_limit: float | None = None,
        initial_phase: float | None = None,
        initial_stance: Literal["left", "right"] = "left",
    ) -> WalkingController: ...
    def tick(
        self,
        time: float,
        joint_angles: _ArrayLike,
        joint_velocities: _ArrayLike,
        foot_contact: _ArrayLike,
        hip_position: _ArrayLike,
        hip_velocity: _ArrayLike,
        dt: float,
    ) -> _Floats: ...
    def set_action(self, hip: float, knee: float) -> None: ...
    def reset(
        self, phase: float | None = None, stance: Literal["left", "right"] | None = None
    ) -> None: ...
    def desired(self, phase: _ArrayLike, deriv: int = 0) -> _Floats: ...
    @property
    def phase(self) -> float: ...
    @property
    def omega(self) -> float: ...
    @property
    def stance(self) -> Literal["left", "right"]: ...
    @property
    def section_crossed(self) -> int | None: ...
    @property
    def last_section(self) -> tuple[int, float] | None: ...
    @property
    def action(self) -> tuple[float, float] | None: ...
    @property
    def modulated_leg(self) -> Literal["left", "right"] | None: ...
    @property
    def desired_angles(self) -> _Floats: ...
    @property
    def desired_velocities(self) -> _Floats: ...
    @property
    def desired_accelerations(self) -> _Floats: ...
    @property
    def pattern(self) -> NominalPattern: ...
