"""simulate, Result and simulate_batch against the CLI and against physics."""

import csv
import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import pamkit


def without_wall_time(summary):
    s = json.loads(json.dumps(summary))
    del s["integrator"]["wall_time_s"]
    return s


@pytest.fixture(scope="module")
def robot():
    return pamkit.Robot.builtin()


@pytest.fixture(scope="module")
def default(robot):
    return pamkit.simulate(robot, pamkit.Scenario())


@pytest.fixture(scope="module")
def cli_default(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "simulate"
    cli("simulate", "--out", out)
    return out


def test_default_summary_equals_the_cli_summary_json(default, cli_default):
    with open(cli_default / "summary.json") as f:
        expected = json.load(f)
    assert without_wall_time(default.summary) == without_wall_time(expected)


def test_columns_hold_the_cli_trajectory_csv(default, cli_default):
    with open(cli_default / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = default.columns
    assert list(cols) == header
    for k, name in enumerate(header):
        col = cols[name]
        if col.dtype.kind == "U":
            assert list(col) == [r[k] for r in body], name
        else:
            assert col.dtype == np.float64
            np.testing.assert_array_equal(col, [float(r[k]) for r in body], err_msg=name)


def test_write_gives_the_cli_files(default, cli_default, tmp_path):
    paths = default.write(tmp_path / "jump")
    names = sorted(p.name for p in paths)
    assert names == sorted(os.listdir(cli_default))
    for n in names:
        if n == "summary.json":
            continue
        assert (tmp_path / "jump" / n).read_bytes() == (cli_default / n).read_bytes(), n
    assert not [p for p in os.listdir(tmp_path / "jump") if p.startswith(".")], "no temporary files left"


def test_to_pandas_has_every_column(default):
    pd = pytest.importorskip("pandas")
    df = default.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(default.columns)
    assert len(df) == len(default.columns["time_s"])


def test_a_symmetric_schedule_gives_symmetric_columns(robot):
    res = pamkit.simulate(robot, pamkit.Scenario(valves={"knee": ("5 ms", "140 ms"), "hip": ("20 ms", "150 ms")}))
    c = res.columns
    for joint in ("hip", "knee"):
        for quantity in ("angle_rad", "torque_N_m", "pressure_kPa", "force_N"):
            for name in (f"{joint}_r_{quantity}", f"{joint}_l_{quantity}"):
                if name not in c:
                    break
            else:
                np.testing.assert_allclose(c[f"{joint}_r_{quantity}"], c[f"{joint}_l_{quantity}"], rtol=1e-9, atol=1e-9)
    feet = [n for n in c if n.endswith("_normal_force_N")]
    assert len(feet) == 2
    np.testing.assert_allclose(c[feet[0]], c[feet[1]], rtol=1e-9, atol=1e-6)
    # A planar symmetric jump goes straight up: no sideways drift of the torso.
    assert np.abs(c["torso_x_m"] - c["torso_x_m"][0]).max() < 1e-9


def test_a_run_to_rest_reports_its_landing(robot):
    res = pamkit.simulate(robot, pamkit.Scenario(valves={"all": ("0 ms", "67 ms")}, end="rest", time_limit="1.5 s"))
    s = res.summary
    assert s["end"] == "fell" and s["landing"]["outcome"] == "fallen"
    assert [p["phase"] for p in s["phases"]] == ["double_support", "flight", "double_support"]
    assert len(s["impacts"]) == 2 and all(i["energy_lost_J"] > 0 for i in s["impacts"])
    assert s["phases"][2]["start_s"] == s["impacts"][0]["time_s"]
    # One flight, from the liftoff to the touchdown, its top the run's jump height.
    [f] = s["flights"]
    assert f["liftoff_s"] == s["phases"][1]["start_s"] and f["touchdown_s"] == s["impacts"][0]["time_s"]
    assert f["liftoff_s"] < f["apex_s"] < f["touchdown_s"] and f["jump_height_m"] == s["jump_height_m"]
    assert abs(f["torso_travel_at_touchdown_m"][0]) < 1e-9


def test_with_stops_at_the_straight_pose_the_same_push_lands_upright(robot):
    stops = pamkit.Robot.builtin("jumping_stops")
    push = pamkit.Scenario(valves={"all": ("0 ms", "68 ms")}, end="rest", time_limit="3 s")
    assert pamkit.simulate(robot, push).summary["landing"]["outcome"] == "fallen"
    s = pamkit.simulate(stops, push).summary
    assert s["end"] == "rest" and s["landing"]["outcome"] == "landed"
    assert s["flights"][0]["jump_height_m"] > 0.15 and s["landing"]["end_torso_height_m"] > 1.05


def test_the_rest_and_fall_bounds_decide_how_a_run_to_rest_ends(robot):
    # A 20 ms push rises without a flight and bobs on the sealed muscles: with the default
    # bounds it is still moving at 1.5 s; loose ones call it at rest, a high fall height fallen.
    push = {"all": ("0 ms", "20 ms")}
    moving = pamkit.simulate(robot, pamkit.Scenario(valves=push, end="rest", time_limit="1.5 s")).summary
    assert moving["end"] == "time_limit"
    loose = pamkit.Scenario(valves=push, end="rest", time_limit="1.5 s", rest_speed="2 m/s", rest_rate="20 rad/s")
    assert pamkit.simulate(robot, loose).summary["end"] == "rest"
    high = pamkit.Scenario(valves=push, end="rest", time_limit="1.5 s", fall_height="0.9 m")
    with pytest.warns(UserWarning, match="fall_height = 0.9 m is not below the torso's start height"):
        assert pamkit.simulate(robot, high).summary["end"] == "fell"
    with pytest.raises(pamkit.UnitError, match="rest_speed"):
        pamkit.Scenario(rest_speed="2 m")


def test_a_biarticular_robot_loads_names_its_muscles_jumps_higher_with_them_and_plans():
    from conftest import REPO

    bi = pamkit.Robot.from_files(REPO / "models" / "jumping_robot.sdf", REPO / "models" / "jumping_biarticular.toml")
    assert bi.actuators == ["knee_r", "hip_r", "hip_l", "knee_l", "bi_r", "bi_l"]
    assert pamkit.Robot.builtin("jumping_biarticular").to_dict() == bi.to_dict()
    with pytest.raises(pamkit.Error, match="builtin:jumping_biarticular"):
        pamkit.Robot.builtin("jumping_triarticular")
    window = ("0 ms", "150 ms")
    shut = ("0 ms", "0 ms")
    mono_only = pamkit.simulate(bi, pamkit.Scenario(valves={"all": shut, "knee": window, "hip": window}, friction="pinned"))
    both = pamkit.simulate(bi, pamkit.Scenario(valves={"all": window}, friction="pinned"))
    assert both.summary["jump_height_m"] > mono_only.summary["jump_height_m"] + 0.05
    muscles = {m["name"]: m for m in both.summary["muscles"]}
    assert muscles["bi_r"]["joint"] == "hip_r" and muscles["bi_r"]["peak_force_N"] > 100
    np.testing.assert_allclose(both.columns["bi_r_force_N"], both.columns["bi_l_force_N"], rtol=1e-9, atol=1e-9)
    planned = pamkit.plan(bi, height="0.3 m")
    assert planned.reached and abs(planned.simulated_height - 0.3) < 0.01


def test_an_asymmetric_schedule_breaks_the_symmetry(robot):
    res = pamkit.simulate(robot, pamkit.Scenario(valves={"knee_r": (0.0, 0.15), "knee_l": (0.0, 0.10), "hip": (0.0, 0.15)}))
    c = res.columns
    assert np.abs(c["knee_r_pressure_kPa"] - c["knee_l_pressure_kPa"]).max() > 1.0


def test_jump_height_rises_with_source_pressure_over_a_batch(robot):
    psi = np.arange(30, 71, 5)
    h = pamkit.simulate_batch(robot, [pamkit.Scenario(source=f"{p} psi") for p in psi], metrics=["jump_height_m"])
    heights = h["jump_height_m"]
    assert heights.dtype == np.float64 and heights.shape == psi.shape
    assert np.all(np.diff(heights) > 0), heights


def test_batch_results_do_not_depend_on_the_thread_count(robot):
    scen = [pamkit.Scenario(source=f"{p} psi", crouch=f"{c} deg") for p in (45, 55, 65) for c in (50, 60, 70)]
    one = pamkit.simulate_batch(robot, scen, nthread=1)
    two = pamkit.simulate_batch(robot, scen, nthread=2)
    assert [without_wall_time(s) for s in one] == [without_wall_time(s) for s in two]
    single = pamkit.simulate(robot, scen[4])
    assert without_wall_time(one[4]) == without_wall_time(single.summary)


def test_a_batch_over_robots_follows_tendon_stiffness(robot):
    soft = robot.with_tendon_stiffness(all="20 N/cm")
    assert [a["tendon_stiffness_N_m"] for a in soft.to_dict()["actuators"]] == [2000.0] * 4
    h = pamkit.simulate_batch([robot, soft], pamkit.Scenario(), metrics=["jump_height_m", "lifted_off"])
    assert h["jump_height_m"][0] > h["jump_height_m"][1] > 0
    np.testing.assert_array_equal(h["lifted_off"], [1.0, 1.0])


def test_ctrl_c_stops_a_batch(robot):
    distinct = [pamkit.Scenario(source=f"{40 + k} psi") for k in range(25)]
    scen = distinct * 800  # 20,000 jumps: about 20 s on two cores
    # The signal arrives while the batch runs (the scenarios are made before the timer starts).
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        pamkit.simulate_batch(robot, scen, nthread=2)
    elapsed = time.monotonic() - started
    assert 0.5 <= elapsed < 3.0, f"the batch must stop soon after Ctrl-C, not run to the end ({elapsed:.2f} s)"


def test_bad_batch_arguments_raise_pamkit_errors(robot):
    with pytest.raises(pamkit.InputError, match="2 robots for 3 scenarios"):
        pamkit.simulate_batch([robot, robot], [pamkit.Scenario()] * 3)
    with pytest.raises(pamkit.InputError, match="nthread"):
        pamkit.simulate_batch(robot, pamkit.Scenario(), nthread=0)
    with pytest.raises(pamkit.InputError, match="unknown key"):
        pamkit.simulate_batch(robot, pamkit.Scenario(), metrics=["height"])


def test_a_batch_issues_each_distinct_warning_once(robot):
    late = pamkit.Scenario(valves={"all": (0.0, "1.5 s")}, time_limit="1 s")
    with pytest.warns(UserWarning) as record:
        out = pamkit.simulate_batch(robot, [late] * 6, metrics=["jump_height_m"])
    messages = [str(w.message) for w in record]
    assert len(messages) == len(set(messages)) == 4, messages  # one per valve, not one per jump
    assert all("end.time_limit = 1000 ms and never happens" in m for m in messages)
    assert out["jump_height_m"].shape == (6,)
    with pytest.warns(UserWarning):
        summaries = pamkit.simulate_batch(robot, late, nthread=1)
    assert len(summaries[0]["warnings"]) == 4
