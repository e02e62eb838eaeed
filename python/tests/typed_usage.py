"""Not a test: code a user would write, checked by `mypy --strict` in CI against the stubs."""

from typing import Optional

import numpy as np

import pamkit

robot = pamkit.Robot.builtin()
scenario = pamkit.Scenario(crouch="60 deg", source="65 psi", valves={"knee": (0.0, "150 ms")}, friction=0.9)
res: pamkit.Result = pamkit.simulate(robot, scenario)
columns: dict[str, np.ndarray] = res.columns
height: float = res.summary["jump_height_m"]
batch = pamkit.simulate_batch(robot, [scenario, scenario.replace(source="50 psi")], metrics=["jump_height_m"])
first: float = float(batch["jump_height_m"][0])
summaries = pamkit.simulate_batch(robot, scenario, nthread=1)
plan: pamkit.Plan = pamkit.plan(robot, height="15 cm")
valves: dict[str, tuple[float, float]] = plan.valves
windows: dict[str, list[tuple[str, float, float]]] = plan.windows
ahead: pamkit.Plan = pamkit.plan(robot, distance=0.15, maneuver="forward")
travelled: Optional[float] = ahead.simulated_distance
landed: pamkit.LandPlan = pamkit.plan_land(pamkit.Robot.builtin("jumping_stops"), height=0.15, rest_by="1.5 s")
twice: list[float] = pamkit.plan_land(height=0.15, second="10 cm", strict=False).flight_heights
rest: Optional[float] = landed.rest_time
fit = pamkit.calib.fit_force({"pressure_kPa": [100.0], "contraction_mm": [1.0], "force_N": [10.0]})
r2: float = fit.metrics["r_squared"]
sweep = pamkit.design.sweep("pulley", points=3, progress=lambda done, total: None)
landed_ahead: Optional[float] = pamkit.plan_land(distance="20 cm", strict=False).rest_time
