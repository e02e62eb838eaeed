"""Robots, scenarios and their errors: pamkit's messages as Python exceptions."""

import pathlib

import pytest

import pamkit

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_a_bad_unit_string_raises_a_unit_error_naming_the_key():
    with pytest.raises(pamkit.UnitError, match=r"start\.crouch.*dgs") as e:
        pamkit.Scenario(crouch="60 dgs")
    assert isinstance(e.value, pamkit.Error)
    with pytest.raises(pamkit.UnitError, match=r"source\.pressure.*give a unit"):
        pamkit.Scenario(source=65)
    with pytest.raises(pamkit.UnitError, match=r"valves\.knee\[0\]\.at"):
        pamkit.Scenario(valves={"knee": ("0 lightyears", 0.15)})


def test_unknown_keywords_and_joints_are_input_errors():
    with pytest.raises(pamkit.InputError, match="unknown keyword \"crouh\""):
        pamkit.Scenario(crouh="60 deg")
    s = pamkit.Scenario(valves={"ankle": (0.0, 0.1)})
    with pytest.raises(pamkit.InputError, match="ankle"):
        pamkit.simulate(pamkit.Robot.builtin(), s)


def test_missing_files_are_file_errors(tmp_path):
    with pytest.raises(pamkit.FileError, match="nothing.sdf"):
        pamkit.Robot.from_files(tmp_path / "nothing.sdf", REPO / "models" / "jumping_robot.toml")
    with pytest.raises(pamkit.FileError, match="nothing.toml"):
        pamkit.Scenario.from_toml(tmp_path / "nothing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('[start]\ncrouch = "60 dgs"\n')
    with pytest.raises(pamkit.FileError, match=r"bad\.toml: start\.crouch"):
        pamkit.Scenario.from_toml(bad)


def test_keywords_set_what_the_file_would():
    s = pamkit.Scenario(crouch="50 deg", source="50 psi", friction="pinned", time_limit="0.8 s")
    d = s.to_dict()
    assert d["start"] == {"crouch": "50 deg"}
    assert d["source"]["pressure"] == "50 psi"
    assert d["contact"]["friction"] == "pinned"
    assert d["end"]["time_limit"] == "0.8 s"
    res = pamkit.simulate(pamkit.Robot.builtin(), s)
    assert res.summary["contact_model"] == "pinned"
    assert res.summary["source_pressure_kPa"] == pytest.approx(50 * 6.894757293168361, rel=1e-9)


def test_the_default_scenario_file_and_the_default_keywords_agree():
    robot = pamkit.Robot.builtin()
    a = pamkit.simulate(robot, pamkit.Scenario.from_toml(REPO / "models" / "default_scenario.toml"))
    b = pamkit.simulate(robot, pamkit.Scenario())
    assert a.summary["jump_height_m"] == b.summary["jump_height_m"]


def test_robot_files_load_as_the_builtin_robot():
    urdf = pamkit.Robot.from_files(REPO / "models" / "jumping_robot.urdf", REPO / "models" / "jumping_robot.toml")
    builtin = pamkit.Robot.builtin()
    assert urdf.actuators == builtin.actuators
    assert urdf.mass == pytest.approx(builtin.mass, rel=1e-12)
    d = builtin.to_dict()
    assert d["mass_kg"] == pytest.approx(sum(l["mass_kg"] for l in d["links"]), rel=1e-12)
    assert sorted(builtin.joints) == sorted(builtin.actuators)


def test_robots_are_immutable():
    r = pamkit.Robot.builtin()
    with pytest.raises(AttributeError):
        r.mass = 3.0
    stiff = r.with_tendon_stiffness(knee="1000 N/cm")
    assert [a["tendon_stiffness_N_m"] for a in stiff.to_dict()["actuators"] if a["joint"].startswith("knee")] == [1e5, 1e5]
    assert r.to_dict() != stiff.to_dict()
    with pytest.raises(pamkit.InputError, match="ankle"):
        r.with_tendon_stiffness(ankle=1e4)
    with pytest.raises(pamkit.UnitError, match="knee"):
        r.with_tendon_stiffness(knee="5 psi")


def test_pulley_radius_changes_the_moment_arm_and_the_jump():
    r = pamkit.Robot.builtin()
    big = r.with_pulley_radius(all="4.5 cm")
    assert {a["transmission"]["radius_m"] for a in big.to_dict()["actuators"]} == {0.045}
    h = pamkit.simulate_batch([r, big], pamkit.Scenario(), metrics=["jump_height_m"])["jump_height_m"]
    assert h[0] != h[1]
    with pytest.raises(pamkit.UnitError, match="all"):
        r.with_pulley_radius(all="-1 cm")
