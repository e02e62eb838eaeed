"""pamkit: model, simulate, plan and design robots driven by pneumatic artificial muscles.

The Python face of the pamkit Rust library (the system of the thesis "Sensing, design
optimization, and motion planning for agile pneumatic artificial muscle-driven robots").
Everything is SI inside; quantities may be given as strings with units wherever pamkit's
files accept them ("60 deg", "65 psi" (gauge), "448 kPa abs", "20 ms").

>>> import pamkit
>>> robot = pamkit.Robot.builtin()
>>> res = pamkit.simulate(robot, pamkit.Scenario(source="65 psi"))
>>> round(res.summary["jump_height_m"], 3)
0.244
>>> batch = pamkit.simulate_batch(robot, [pamkit.Scenario(source=f"{p} psi") for p in (40, 50, 60)],
...                               metrics=["jump_height_m"])
"""

from ._pamkit import (
    Error,
    FileError,
    InputError,
    LandPlan,
    Plan,
    Result,
    Robot,
    Scenario,
    SolverError,
    UnitError,
    __version__,
    plan,
    plan_land,
    simulate,
    simulate_batch,
)
from . import calib, design

__all__ = [
    "Error",
    "FileError",
    "InputError",
    "LandPlan",
    "Plan",
    "Result",
    "Robot",
    "Scenario",
    "SolverError",
    "UnitError",
    "__version__",
    "calib",
    "design",
    "plan",
    "plan_land",
    "simulate",
    "simulate_batch",
]
