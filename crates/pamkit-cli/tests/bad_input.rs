//! The bad inputs users reported (issue "Bad input never gives a plausible-looking wrong
//! answer"), each through the real binary: an error naming the file and the key, or a warning
//! on stderr and in `summary.json`, never a silent wrong result.

use std::path::{Path, PathBuf};

mod common;
use common::pamkit_in as pamkit;

const SCENARIO: &str = include_str!("../../../models/default_scenario.toml");
const ACTUATION: &str = include_str!("../../../models/jumping_robot.toml");
const STUDY: &str = include_str!("../../../models/example_study.toml");

/// A fresh, empty folder for one test.
fn sandbox(name: &str) -> PathBuf {
    common::sandbox("bad-input", name)
}

/// `args` must fail (exit 2) with one error line containing every needle, and write no `out`.
fn refused(dir: &Path, args: &[&str], needles: &[&str]) {
    let out = pamkit(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "pamkit {args:?} should fail: {err}");
    assert_eq!(err.trim().lines().count(), 1, "one error line expected: {err}");
    for n in needles {
        assert!(
            err.contains(n),
            "pamkit {args:?}: the error should mention {n:?}: {err}"
        );
    }
    assert!(!dir.join("out").exists(), "pamkit {args:?} left an output folder");
}

/// The default scenario with `from` replaced by `to` (which must occur), written to `name`.
fn scenario(dir: &Path, name: &str, from: &str, to: &str) -> String {
    assert!(SCENARIO.contains(from), "{from:?}");
    std::fs::write(dir.join(name), SCENARIO.replace(from, to)).unwrap();
    name.to_string()
}

#[test]
fn a_bare_source_pressure_is_refused_rather_than_read_as_65_pa_absolute() {
    let d = sandbox("bare");
    let f = scenario(
        &d,
        "bare.toml",
        "# [source]\n# pressure = \"65 psi\"",
        "[source]\npressure = 65",
    );
    refused(
        &d,
        &["simulate", &f, "--out", "out"],
        &["bare.toml", "source.pressure", "without a unit", "\"65 psi\" is gauge"],
    );
    refused(
        &d,
        &["simulate", "--source", "65", "--out", "out"],
        &["--source", "without a unit"],
    );
}

/// The default scenario on a fixed-step rk4 integrator with `step`, written to `name`.
fn rk4(dir: &Path, name: &str, step: &str) -> String {
    let f = scenario(
        dir,
        name,
        "rtol = 1e-5\nmax_step = \"20 ms\"",
        &format!("step = \"{step}\""),
    );
    let text = std::fs::read_to_string(dir.join(&f)).unwrap();
    assert!(text.contains("method = \"dopri5\""));
    std::fs::write(dir.join(&f), text.replace("method = \"dopri5\"", "method = \"rk4\"")).unwrap();
    f
}

#[test]
fn a_coarse_step_is_refused_with_a_finer_one_suggested() {
    let d = sandbox("coarse");
    let f = rk4(&d, "coarse.toml", "1 s");
    refused(
        &d,
        &["simulate", &f, "--out", "out"],
        &["coarse.toml", "too coarse", "drifted", "integrator.step = \"100 ms\""],
    );
}

#[test]
fn a_huge_tank_and_source_are_refused_with_their_plausible_range() {
    let d = sandbox("huge");
    assert!(ACTUATION.contains("volume = \"1.475 L\""));
    std::fs::write(
        d.join("huge.toml"),
        ACTUATION.replace("volume = \"1.475 L\"", "volume = \"1e308 L\""),
    )
    .unwrap();
    refused(
        &d,
        &["simulate", "--actuation", "huge.toml", "--out", "out"],
        &["huge.toml", "source.volume", "plausible tank volume", "0.001 to 1000 L"],
    );
    refused(&d, &["simulate", "--source", "1e308", "--out", "out"], &["--source"]);
    refused(
        &d,
        &["simulate", "--source", "20 MPa", "--out", "out"],
        &["--source", "plausible tank or source pressure", "1 to 10000 kPa abs"],
    );
}

#[test]
fn an_empty_scenario_runs_with_a_warning_on_stderr_and_in_the_summary() {
    let d = sandbox("empty");
    std::fs::write(d.join("empty.toml"), "").unwrap();
    let out = pamkit(&d, &["simulate", "empty.toml", "--out", "out"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("warning: valves: no valve inflates"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap()).unwrap();
    let w = summary["warnings"].as_array().expect("a warnings list");
    assert!(
        w.iter().any(|x| x.as_str().unwrap().contains("no valve inflates")),
        "{w:?}"
    );
    // The default jump has none.
    let out = pamkit(&d, &["simulate", "--out", "default"]);
    assert!(out.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("default/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["warnings"], serde_json::json!([]));
}

#[test]
fn valve_specs_without_a_group_or_with_a_repeated_one_are_refused() {
    let d = sandbox("valves");
    refused(
        &d,
        &["simulate", "--valves", "=0:0.1", "--out", "out"],
        &["--valves", "names no group"],
    );
    refused(
        &d,
        &["simulate", "--valves", "knee=0:0.15,knee=0.2:0.3", "--out", "out"],
        &["--valves", "knee", "given twice"],
    );
    refused(
        &d,
        &["simulate", "--valves", "knee=0.15:0.2:0.3", "--out", "out"],
        &["--valves", "knee", "open:close"],
    );
}

#[test]
fn calibration_data_whose_header_units_do_not_match_is_refused() {
    // kPa, cm and N data under psi, m and kN headers: a 5 m contraction, a 1.5 MN force.
    let d = sandbox("units");
    let mut csv = String::from("pressure_psi,contraction_m,force_kN\n");
    for p in [100.0, 200.0, 300.0, 400.0] {
        for c in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
            csv.push_str(&format!("{p},{c},{}\n", 3.0 * p - 40.0 * c));
        }
    }
    std::fs::write(d.join("mixed.csv"), csv).unwrap();
    refused(
        &d,
        &["calib", "fit-force", "mixed.csv", "--out", "out"],
        &["mixed.csv", "contraction_m", "plausible muscle contraction"],
    );
}

#[test]
fn sweeps_refuse_fewer_than_two_points() {
    let d = sandbox("points");
    refused(
        &d,
        &["design", "pulley", "--points", "0", "--out", "out"],
        &["points = 0", "at least 2 points"],
    );
    refused(
        &d,
        &["design", "stiffness", "--points", "1", "--out", "out"],
        &["points = 1", "at least 2 points"],
    );
}

#[test]
fn study_typos_and_escaping_names_are_refused() {
    let d = sandbox("study");
    assert!(STUDY.contains("particles = 200"));
    std::fs::write(d.join("typo.toml"), STUDY.replace("particles = 200", "particle = 20")).unwrap();
    refused(
        &d,
        &["design", "pso", "typo.toml", "--out", "out"],
        &["typo.toml", "swarm.particle", "did you mean `particles`"],
    );
    std::fs::write(
        d.join("escape.toml"),
        STUDY.replace("name = \"knee-pulley-hip-cam\"", "name = \"../../escape\""),
    )
    .unwrap();
    refused(
        &d,
        &["design", "pso", "escape.toml", "--out", "out"],
        &["escape.toml", "name"],
    );
}

#[test]
fn a_schedule_file_with_other_tables_is_refused() {
    let d = sandbox("schedule");
    std::fs::write(
        d.join("s.toml"),
        "[valves]\nall = { open = \"0 s\", close = \"150 ms\" }\n[start]\ncrouch = \"50 deg\"\n",
    )
    .unwrap();
    refused(
        &d,
        &["simulate", "--schedule", "s.toml", "--out", "out"],
        &["s.toml", "start", "only a [valves] table"],
    );
}

#[test]
fn runs_too_large_are_refused_before_they_start_unless_forced() {
    let d = sandbox("size");
    let tiny = rk4(&d, "tiny.toml", "1e-9 s");
    let started = std::time::Instant::now();
    refused(
        &d,
        &["simulate", &tiny, "--out", "out"],
        &["tiny.toml", "integrator", "1.00e9 steps", "--force"],
    );
    // Refused from the scenario alone, not after running: well under the run's minutes (a
    // loose bound that only a run of the integration itself would exceed).
    assert!(started.elapsed().as_secs() < 30);
    let fine = scenario(&d, "fine.toml", "interval = \"1 ms\"", "interval = \"1e-6 s\"");
    refused(
        &d,
        &["simulate", &fine, "--out", "out"],
        &["fine.toml", "output.interval", "MB", "--force"],
    );
}

#[test]
fn an_estimate_baseline_longer_than_the_log_is_refused() {
    let d = sandbox("baseline");
    let ok = |args: &[&str]| {
        let out = pamkit(&d, args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    ok(&["calib", "synth", "--out", "bench"]);
    let blocked: Vec<String> = (1..=4).map(|i| format!("bench/muscle{i}_blocked_force.csv")).collect();
    let mut args = vec!["calib", "fit-sensor"];
    args.extend(blocked.iter().map(String::as_str));
    args.extend(["--out", "fit"]);
    ok(&args);
    let logs: Vec<String> = std::fs::read_dir(d.join("bench"))
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().to_string_lossy().into_owned();
            name.starts_with("arm_").then(|| format!("bench/{name}"))
        })
        .collect();
    assert!(!logs.is_empty(), "calib synth wrote arm logs");
    let mut args = vec!["estimate", "arm"];
    args.extend(logs.iter().map(String::as_str));
    args.extend([
        "--calibration",
        "fit/calibration.toml",
        "--baseline",
        "1e9s",
        "--out",
        "out",
    ]);
    refused(&d, &args, &["baseline", "covers all of trial"]);
}

#[test]
fn a_closed_output_pipe_ends_quietly_not_with_a_panic() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(["model", "show"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the reading end before pamkit prints, as `pamkit … | head -0` would.
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(matches!(o.status.code(), Some(0 | 141)), "{:?}: {err}", o.status);
}
