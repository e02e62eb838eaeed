"""Type stubs of the extension module (written by hand; numpy arrays are float64)."""

import os
from typing import Any, Callable, Literal, Mapping, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]
#: A number in SI units, or a string with a unit ("60 deg", "65 psi", "20 ms").
Quantity = Union[float, int, str]
FloatArray = npt.NDArray[np.float64]

class Error(Exception):
    """Any pamkit error; the message is the one the pamkit CLI prints."""

class FileError(Error):
    """A file cannot be read, or its contents are not what pamkit expects."""

class UnitError(Error):
    """A quantity has a missing or unknown unit, or a value out of its plausible range."""

class InputError(Error):
    """An argument is not valid (an unknown key or joint, a wrong shape, an impossible setting)."""

class SolverError(Error):
    """A simulation, plan, fit or study could not finish, or did not reach its goal."""

class Robot:
    """An immutable robot: links and joints, muscles, tendons, transmissions and tank."""

    @staticmethod
    def builtin(actuation: Literal["jumping_robot", "jumping_biarticular", "jumping_stops"] = "jumping_robot") -> Robot: ...
    @staticmethod
    def from_files(description: PathLike, actuation: PathLike) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def joints(self) -> list[str]: ...
    @property
    def actuators(self) -> list[str]: ...
    @property
    def mass(self) -> float: ...
    @property
    def standing_height(self) -> float: ...
    def to_dict(self) -> dict[str, Any]: ...
    def with_tendon_stiffness(self, **groups: Quantity) -> Robot: ...
    def with_pulley_radius(self, **groups: Quantity) -> Robot: ...

ValveWindow = Union[tuple[Quantity, Quantity], Sequence[Mapping[str, Quantity]]]

class Scenario:
    """A jump to simulate: a scenario file's contents, changed by keywords."""

    def __init__(
        self,
        *,
        crouch: Optional[Quantity] = ...,
        joints: Optional[Mapping[str, Quantity]] = ...,
        source: Optional[str] = ...,
        valves: Optional[Mapping[str, ValveWindow]] = ...,
        friction: Optional[Union[float, Literal["pinned"]]] = ...,
        end: Optional[Literal["apex", "landing", "rest", "time"]] = ...,
        time_limit: Optional[Quantity] = ...,
        rest_speed: Optional[Quantity] = ...,
        rest_rate: Optional[Quantity] = ...,
        rest_dwell: Optional[Quantity] = ...,
        fall_height: Optional[Quantity] = ...,
        integrator: Optional[Literal["dopri5", "rk4"]] = ...,
        rtol: Optional[float] = ...,
        max_step: Optional[Quantity] = ...,
        step: Optional[Quantity] = ...,
        output_interval: Optional[Quantity] = ...,
        robot: Optional[str] = ...,
    ) -> None: ...
    @staticmethod
    def from_toml(path: PathLike, **kw: Any) -> Scenario: ...
    def replace(self, **kw: Any) -> Scenario: ...
    def robot(self) -> Robot: ...
    def to_dict(self) -> dict[str, Any]: ...

class Result:
    """One simulated jump with everything `pamkit simulate` writes."""

    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def columns(self) -> dict[str, np.ndarray]: ...
    @property
    def jump_height(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...
    def to_pandas(self) -> Any: ...
    def write(self, dir: PathLike) -> list[os.PathLike[str]]: ...

class Plan:
    """A planned jump: valve times, the graph's and the simulation's heights, the report."""

    @property
    def valves(self) -> dict[str, tuple[float, float]]: ...
    @property
    def windows(self) -> dict[str, list[tuple[str, float, float]]]: ...
    @property
    def target_height(self) -> float: ...
    @property
    def planned_height(self) -> float: ...
    @property
    def simulated_height(self) -> float: ...
    @property
    def target_distance(self) -> Optional[float]: ...
    @property
    def planned_distance(self) -> Optional[float]: ...
    @property
    def simulated_distance(self) -> Optional[float]: ...
    @property
    def reached(self) -> bool: ...
    @property
    def miss(self) -> Optional[str]: ...
    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def schedule(self) -> Scenario: ...

class LandPlan:
    """A land plan: whether the goal is met, the best run's jump and rest, its schedule, the report."""

    @property
    def met(self) -> bool: ...
    @property
    def jump_height(self) -> Optional[float]: ...
    @property
    def flight_heights(self) -> list[float]: ...
    @property
    def rest_time(self) -> Optional[float]: ...
    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def schedule(self) -> Scenario: ...

def simulate(robot: Optional[Robot] = None, scenario: Optional[Scenario] = None) -> Result: ...
@overload
def simulate_batch(
    robot: Union[Robot, Sequence[Robot]],
    scenarios: Union[Scenario, Sequence[Scenario]],
    nthread: Optional[int] = None,
    metrics: None = None,
) -> list[dict[str, Any]]: ...
@overload
def simulate_batch(
    robot: Union[Robot, Sequence[Robot]],
    scenarios: Union[Scenario, Sequence[Scenario]],
    nthread: Optional[int] = None,
    *,
    metrics: Sequence[str],
) -> dict[str, FloatArray]: ...
def plan(
    robot: Optional[Robot] = None,
    height: Optional[Quantity] = None,
    scenario: Optional[Scenario] = None,
    intervals_per_phase: Optional[int] = None,
    symmetric: bool = False,
    max_iterations: int = 40,
    progress: Optional[Callable[[int, float], Any]] = None,
    strict: bool = True,
    maneuver: Optional[Literal["squat", "countermovement", "forward"]] = None,
    distance: Optional[Quantity] = None,
) -> Plan: ...
def plan_land(
    robot: Optional[Robot] = None,
    height: Optional[Quantity] = None,
    rest_by: Optional[Quantity] = None,
    scenario: Optional[Scenario] = None,
    particles: int = 64,
    iterations: int = 40,
    seed: int = 3,
    strict: bool = True,
    second: Optional[Quantity] = None,
    distance: Optional[Quantity] = None,
) -> LandPlan: ...

Columns = Sequence[tuple[str, Sequence[float]]]

def fit_force(columns: Columns, terms_text: str = "cubic", source_name: str = "DataFrame") -> dict[str, Any]: ...
def fit_volume(columns: Columns, degree: int = 3, source_name: str = "DataFrame") -> dict[str, Any]: ...
def fit_sensor(muscles: Sequence[tuple[str, Columns]], terms_text: str = "3,3") -> dict[str, Any]: ...
def estimate_arm(
    columns: Columns,
    calibration_toml: str,
    arm_toml: Optional[str] = None,
    baseline: float = 5.0,
    smooth: int = 100,
    baseline_forces: bool = True,
) -> dict[str, Any]: ...
def design_sweep(
    study: str, points: int = 21, progress: Optional[Callable[[int, int], Any]] = None
) -> dict[str, Any]: ...
def design_pso(
    study: Union[str, Mapping[str, Any]],
    particles: Optional[int] = None,
    iterations: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> dict[str, Any]: ...
def design_knee_exo(pressure: str = "150 kPa") -> dict[str, Any]: ...
