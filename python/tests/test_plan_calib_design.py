"""plan, the calibration fits and the design studies against the CLI and the targets."""

import json
from pathlib import Path

import numpy as np
import pytest

import pamkit


def test_a_plan_simulates_to_its_target():
    robot = pamkit.Robot.builtin()
    p = pamkit.plan(robot, height="15 cm")
    assert p.reached and p.miss is None
    assert set(p.valves) == set(robot.actuators)
    res = pamkit.simulate(robot, p.schedule)
    assert abs(res.summary["jump_height_m"] - 0.15) < 0.01
    # The planner verifies with the thesis' pinned feet; the default scenario's Coulomb feet
    # jump within millimetres of it.
    assert res.summary["jump_height_m"] == pytest.approx(p.simulated_height, abs=5e-3)
    assert p.report["target_height_m"] == 0.15
    # The report's landing check is the schedule run on to rest (at least 3 s).
    rest = pamkit.simulate(robot, p.schedule.replace(end="rest", time_limit="3 s")).summary
    assert p.report["landing"]["outcome"] == rest["landing"]["outcome"] == "fallen"
    assert p.report["landing"]["end_s"] == pytest.approx(rest["end_time_s"], abs=1e-9)


def test_an_unreachable_plan_explains_itself():
    # Few iterations: the target is out of the valve bounds' reach whatever the solver does.
    robot = pamkit.Robot.builtin()
    with pytest.raises(pamkit.SolverError, match="no plan reaches 0.600 m: the closest reachable height is") as e:
        pamkit.plan(robot, height=0.6, max_iterations=3)
    p = pamkit.plan(robot, height=0.6, max_iterations=3, strict=False)
    assert not p.reached and p.miss == str(e.value)
    assert p.simulated_height < 0.6


def test_a_countermovement_plans_above_the_squat_jumps_reach():
    robot = pamkit.Robot.builtin()
    squat = pamkit.plan(robot, height=0.35, strict=False)
    assert not squat.reached and squat.simulated_height < 0.3
    p = pamkit.plan(robot, height=0.35, maneuver="countermovement")
    assert p.reached and p.report["sink_s"] > 0.05
    assert all(w[0] > 0.05 for w in p.valves.values())
    with pytest.raises(pamkit.InputError, match="maneuver"):
        pamkit.plan(robot, height=0.35, maneuver="backflip")


def test_a_forward_plan_travels_its_distance_with_coulomb_feet():
    robot = pamkit.Robot.builtin()
    p = pamkit.plan(robot, distance="15 cm")
    assert p.reached and p.target_distance == pytest.approx(0.15)
    assert p.planned_distance == pytest.approx(0.15, abs=1e-3)
    assert p.simulated_distance == pytest.approx(0.15, abs=5e-3)
    assert p.report["travel"]["target_m"] == pytest.approx(0.15)
    # The left side (trailing toward +x) opens later.
    assert p.valves["knee_l"][0] > p.valves["knee_r"][0]
    res = pamkit.simulate(robot, p.schedule.replace(end="landing"))
    travel = res.summary["flights"][0]["torso_travel_at_touchdown_m"][0]
    assert travel == pytest.approx(0.15, abs=0.02)
    # A height goal too: the flight's apex is planned as well.
    both = pamkit.plan(robot, distance=0.2, height="15 cm")
    assert both.reached and both.simulated_height == pytest.approx(0.15, abs=5e-3)
    assert both.simulated_distance == pytest.approx(0.2, abs=5e-3)
    with pytest.raises(pamkit.InputError, match="forward jump's goal"):
        pamkit.plan(robot, distance=0.2, maneuver="squat")


def test_a_force_fit_on_a_dataframe_equals_the_cli_fit(bench, cli, tmp_path):
    pd = pytest.importorskip("pandas")
    csv_path = bench / "mesh_blocked_force.csv"
    df = pd.read_csv(csv_path)
    fit = pamkit.calib.fit_force(df, terms="cubic")
    cli("calib", "fit-force", csv_path, "--out", tmp_path / "fit")
    with open(tmp_path / "fit" / "force_fit.json") as f:
        expected = json.load(f)
    assert [list(t) for t in fit.coefficients] == expected["coefficients_SI"]
    assert fit.to_dict()["coefficients_cm_kPa_N"] == [tuple(t) for t in expected["coefficients_cm_kPa_N"]]
    c, p, f = fit.to_dict()["contraction_m"], fit.to_dict()["pressure_Pa_gauge"], fit.to_dict()["force_N"]
    rmse = np.sqrt(np.mean((fit.predict(c, p) - f) ** 2))
    assert rmse == pytest.approx(fit.metrics["rmse"], rel=1e-9)
    # The same fit from a dict of arrays and from the CSV path.
    again = pamkit.calib.fit_force({k: df[k].to_numpy() for k in df.columns})
    assert again.coefficients == fit.coefficients
    assert pamkit.calib.fit_force(csv_path).coefficients == fit.coefficients


def test_a_volume_fit_equals_the_cli_fit(bench, cli, tmp_path):
    fit = pamkit.calib.fit_volume(bench / "mesh_volume.csv", degree=3)
    cli("calib", "fit-volume", bench / "mesh_volume.csv", "--out", tmp_path / "fit")
    with open(tmp_path / "fit" / "volume_fit.json") as f:
        expected = json.load(f)
    key = next(k for k in expected if k.startswith("coefficients") and "SI" in k)
    assert fit.coefficients == expected[key]


def test_fit_errors_name_the_column():
    with pytest.raises(pamkit.InputError, match="force"):
        pamkit.calib.fit_force({"pressure_kPa": [1.0, 2.0], "contraction_mm": [1.0, 2.0]})
    with pytest.raises(pamkit.Error, match="column"):
        pamkit.calib.fit_force({"pressure_kPa": [1.0, 2.0], "contraction_mm": [1.0], "force_N": [3.0, 4.0]})


def test_sensor_fits_and_the_arm_estimate_match_the_cli(bench, cli, tmp_path):
    tomllib = pytest.importorskip("tomllib")
    files = {f"m{k}": bench / f"muscle{k}_blocked_force.csv" for k in range(1, 5)}
    cal = pamkit.calib.fit_sensor(files)
    cli("calib", "fit-sensor", *files.values(), "--out", tmp_path / "fs")
    ours = tomllib.loads(cal["calibration_toml"])["muscle"]
    theirs = tomllib.loads((tmp_path / "fs" / "calibration.toml").read_text())["muscle"]
    for a, b in zip(ours, theirs):
        assert a["name"] == b["name"]
        assert a["contraction_m"] == b["contraction_m"] and a["force_N"] == b["force_N"]
    log = bench / "arm_ellipse_16cms.csv"
    est = pamkit.calib.estimate_arm(log, cal["calibration_toml"])
    cli("estimate", "arm", log, "--calibration", tmp_path / "fs" / "calibration.toml", "--out", tmp_path / "ea")
    with open(tmp_path / "ea" / "arm_ellipse_16cms_estimates.csv") as f:
        header = f.readline().strip().split(",")
        rows = np.loadtxt(f, delimiter=",")
    q1 = rows[:, header.index("q1_deg")]
    np.testing.assert_allclose(np.degrees(est["q1_rad"]), q1, rtol=1e-12, atol=1e-9)
    truth = rows[:, header.index("q1_true_deg")]
    assert np.median(np.abs(np.degrees(est["q1_rad"]) - truth)) < 3.0


def test_a_sweep_equals_the_cli_study(cli, tmp_path):
    calls = []
    s = pamkit.design.sweep("pulley", points=4, progress=lambda done, total: calls.append((done, total)))
    cli("design", "pulley", "--points", "4", "--out", tmp_path / "pulley")
    assert s["csv"] == (tmp_path / "pulley" / "pulley.csv").read_text()
    assert calls[-1] == (4, 4)
    h = s["columns"]["jump_height_m"]
    assert h.shape == (4,) and np.all(np.isfinite(h))
    assert s["findings"] and all("verdict" in f for f in s["findings"])


def test_a_swarm_is_deterministic_and_reports_progress():
    study = {
        "name": "pulley",
        "variable": [{"parameter": "pulley_radius", "joints": "all", "min": "1 cm", "max": "4 cm"}],
        "swarm": {"particles": 12, "iterations": 4, "seed": 3},
    }
    seen = []
    a = pamkit.design.pso(study, progress=lambda i, n: seen.append((i, n)))
    b = pamkit.design.pso(study)
    assert a["best_design"] == b["best_design"] and a["history"] == b["history"]
    assert seen[-1] == (4, 4)
    best = [h for _, h in a["history"]]
    assert all(x <= y for x, y in zip(best, best[1:])), "the best so far never gets worse"
    assert 0.01 <= a["best_design"]["all_pulley_radius_m"] <= 0.04


def test_the_knee_exo_study_runs():
    exo = pamkit.design.knee_exo("150 kPa")
    assert exo["pressure_kPa_gauge"] == pytest.approx(150.0)
    assert exo["best"]["mean_torque_20_to_0_N_m"] >= exo["pulley"]["mean_torque_20_to_0_N_m"]


def test_fit_warnings_read_as_the_cli_prints_them(bench, cli, tmp_path):
    files = {f"m{k}": bench / f"muscle{k}_blocked_force.csv" for k in range(1, 5)}
    cal = pamkit.calib.fit_sensor(files)
    out = cli("calib", "fit-sensor", *files.values(), "--out", tmp_path / "fs").stdout
    ours = [f"  warning ({m}, {what}): {w}" for m, d in cal["muscles"].items() for what in ("contraction", "force")
            for w in d[what]["warnings"]]
    assert ours, "the virtual bench's sensor data have isolated points"
    assert ours == [line for line in out.splitlines() if line.startswith("  warning (")]


def test_a_plan_keeps_every_window_of_an_inflate_vent_inflate_scenario():
    repo = Path(__file__).resolve().parents[2]
    robot = pamkit.Robot.builtin()
    scenario = pamkit.Scenario.from_toml(repo / "models" / "reinflate_plan.toml")
    p = pamkit.plan(robot, height=0.15, scenario=scenario)
    assert p.reached and p.simulated_height == pytest.approx(0.15, abs=3e-3)
    for joint, w in p.windows.items():
        assert [a for a, _, _ in w] == ["inflate", "vent", "inflate"], joint
        assert all(o < c for _, o, c in w)
        assert p.valves[joint] == (w[0][1], w[0][2])
    # The schedule carries every window: simulated, it jumps as the plan's check on the
    # scenario's own feet did.
    res = pamkit.simulate(robot, p.schedule)
    feet = p.report["on_scenario_feet"]["jump_height_m"]
    assert res.summary["jump_height_m"] == pytest.approx(feet, abs=1e-6)


def test_a_land_plan_of_the_stopped_robot_rests_upright_by_its_deadline():
    stops = pamkit.Robot.builtin("jumping_stops")
    p = pamkit.plan_land(stops, height="15 cm")
    assert p.met and abs(p.jump_height - 0.15) <= 0.01 and p.rest_time <= 1.5
    assert p.report["met"] is True and p.report["goal"]["rest_by_s"] == 1.5
    # The returned schedule, simulated to rest, lands as the plan says.
    s = pamkit.simulate(stops, p.schedule).summary
    assert s["landing"]["outcome"] == "landed"
    assert s["end_time_s"] == pytest.approx(p.rest_time, abs=1e-9)


def test_a_land_goal_out_of_reach_names_the_closest_run():
    with pytest.raises(pamkit.SolverError, match="closest"):
        pamkit.plan_land(pamkit.Robot.builtin(), height=0.15, particles=8, iterations=2)
    p = pamkit.plan_land(pamkit.Robot.builtin(), height=0.15, particles=8, iterations=2, strict=False)
    # 16 bisections of the push, its run, and the 8 × 2 swarm in full (nothing lands as built).
    assert not p.met and p.report["search"]["evaluations"] == 16 + 1 + 16
    with pytest.raises(pamkit.InputError, match="height"):
        pamkit.plan_land(height=-1)
    with pytest.raises(pamkit.InputError, match="second"):
        pamkit.plan_land(height=0.15, second="-1 cm")


def test_a_double_jump_of_the_stopped_robot_flies_twice_and_lands_upright():
    stops = pamkit.Robot.builtin("jumping_stops")
    p = pamkit.plan_land(stops, height=0.15, second="10 cm")
    assert p.met and p.report["goal"]["kind"] == "double-jump" and p.report["goal"]["rest_by_s"] == 3.0
    first, second = p.flight_heights[:2]
    assert abs(first - 0.15) <= 0.02 and abs(second - 0.10) <= 0.02
    s = pamkit.simulate(stops, p.schedule).summary
    assert s["landing"]["outcome"] == "landed" and len(s["flights"]) >= 2
    assert s["end_time_s"] == pytest.approx(p.rest_time, abs=1e-9)


def test_a_forward_jump_of_the_stopped_robot_travels_and_lands_upright():
    stops = pamkit.Robot.builtin("jumping_stops")
    p = pamkit.plan_land(stops, distance="20 cm")
    assert p.met and p.report["goal"]["kind"] == "forward"
    assert abs(p.report["travel_m"] - 0.2) <= 0.02 and p.rest_time <= 1.5
    s = pamkit.simulate(stops, p.schedule).summary
    assert s["landing"]["outcome"] == "landed"
    assert s["flights"][0]["torso_travel_at_touchdown_m"][0] == pytest.approx(p.report["travel_m"], abs=1e-9)
    with pytest.raises(pamkit.InputError, match="distance"):
        pamkit.plan_land(stops, distance=0)
    with pytest.raises(pamkit.InputError, match="not both"):
        pamkit.plan_land(stops, height=0.15, second=0.1, distance=0.2)
