//! `pamkit compare` end to end: a simulated jump against a copy of itself made to look like a
//! measured log (20 ms late on its own clock, one pressure sensor 1 kPa high, valve columns, a
//! text column), and bad input failing with the file, line and column.

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::{arg, pamkit};
use std::process::Command;

/// A fresh, empty folder for one test.
fn scratch(tag: &str) -> PathBuf {
    common::sandbox("compare", tag)
}

/// Simulate the default jump into `dir/sim` and return its trajectory's path.
fn simulated_jump(dir: &Path) -> PathBuf {
    let out = dir.join("sim");
    let o = pamkit(&["simulate", "--out", arg(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("trajectory.csv")
}

/// The columns a measured log keeps, besides the time.
const LOGGED: [&str; 12] = [
    "contact_phase",
    "knee_r_pressure_kPa",
    "hip_r_pressure_kPa",
    "hip_l_pressure_kPa",
    "knee_l_pressure_kPa",
    "tank_pressure_kPa",
    "knee_r_angle_rad",
    "hip_r_angle_rad",
    "hip_l_angle_rad",
    "knee_l_angle_rad",
    "torso_x_m",
    "torso_z_m",
];

/// A "measured" log from a trajectory: its time 20 ms late, the [`LOGGED`] columns,
/// `knee_r_pressure_kPa` 1 kPa high, and a `valve_<joint>` code column per muscle (1 inflate
/// until 150 ms, then 0 seal).
fn measured_log(trajectory: &Path) -> String {
    let text = std::fs::read_to_string(trajectory).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let index = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let joints = ["knee_r", "hip_r", "hip_l", "knee_l"];
    let mut out = String::from("time_s,");
    out.push_str(&LOGGED.join(","));
    for j in joints {
        out.push_str(&format!(",valve_{j}"));
    }
    out.push('\n');
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let t: f64 = cells[index("time_s")].parse().unwrap();
        let mut row = vec![format!("{}", t + 0.020)];
        for name in LOGGED {
            let cell = cells[index(name)];
            row.push(if name == "knee_r_pressure_kPa" {
                format!("{}", cell.parse::<f64>().unwrap() + 1.0)
            } else {
                cell.to_string()
            });
        }
        let code = if t < 0.15 { "1" } else { "0" };
        row.extend(joints.iter().map(|_| code.to_string()));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// Every name under `dir`, hidden ones included, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The channel row of `column` in compare.json.
fn channel<'a>(j: &'a Value, column: &str) -> &'a Value {
    j["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["column"] == column)
        .unwrap_or_else(|| panic!("no channel {column}"))
}

#[test]
fn a_simulated_jump_20_ms_late_with_a_biased_sensor_is_realigned() {
    let dir = scratch("shifted");
    let sim = simulated_jump(&dir);
    let log = dir.join("log.csv");
    std::fs::write(&log, measured_log(&sim)).unwrap();
    let out = dir.join("cmp");
    let o = pamkit(&["compare", arg(&log), arg(&sim), "--out", arg(&out)]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}{stdout}", String::from_utf8_lossy(&o.stderr));

    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    assert_eq!(j["measured"]["file"], arg(&log));
    assert_eq!(j["simulated"]["file"], arg(&sim));
    assert_eq!(j["offset"]["convention"], "measured(t) ≈ simulated(t − offset)");
    // 1 ms samples: the 20 ms lag to a tenth of a sample, despite the biased sensor.
    let offset = j["offset"]["offset_ms"].as_f64().unwrap();
    assert!((offset - 20.0).abs() < 0.1, "offset {offset} ms");
    assert_eq!(j["offset"]["at_search_edge"], false);
    assert_eq!(j["channels"].as_array().unwrap().len(), 11);

    let knee = channel(&j, "knee_r_pressure_kPa");
    assert_eq!(knee["unit"], "kPa");
    let rms = knee["at_offset"]["rms"].as_f64().unwrap();
    let bias = knee["at_offset"]["mean_error"].as_f64().unwrap();
    assert!((rms - 1.0).abs() < 0.05 && (bias - 1.0).abs() < 0.05, "{knee}");
    assert!(knee["at_zero_offset"]["rms"].as_f64().unwrap() > 10.0, "{knee}");
    for c in [
        "hip_r_pressure_kPa",
        "hip_l_pressure_kPa",
        "knee_l_pressure_kPa",
        "tank_pressure_kPa",
    ] {
        let rms = channel(&j, c)["at_offset"]["rms"].as_f64().unwrap();
        assert!(rms < 0.1, "{c}: {rms} kPa");
    }
    for c in [
        "knee_r_angle_rad",
        "hip_r_angle_rad",
        "hip_l_angle_rad",
        "knee_l_angle_rad",
    ] {
        let ch = channel(&j, c);
        assert_eq!(ch["unit"], "rad");
        assert!(ch["at_offset"]["rms"].as_f64().unwrap() < 1e-3, "{ch}");
        assert!(ch["at_offset"]["samples"].as_u64().unwrap() > 400, "{ch}");
    }

    let g = &j["groups"];
    let muscles: Vec<&str> = g["muscle_pressure_rms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["muscle"].as_str().unwrap())
        .collect();
    assert_eq!(muscles, ["knee_r", "hip_r", "hip_l", "knee_l"], "the tank is no muscle");
    let angle = &g["joint_angle_rms"][0];
    assert_eq!(angle["joint"], "knee_r");
    let (rad, deg) = (angle["rms_rad"].as_f64().unwrap(), angle["rms_deg"].as_f64().unwrap());
    assert!((deg - rad.to_degrees()).abs() < 1e-12);
    assert!(g["torso_location"]["rmse_m"].as_f64().unwrap() < 1e-3, "{g}");
    let jump = &g["jump_height"];
    assert!(jump["error_m"].as_f64().unwrap().abs() < 1e-3, "{jump}");
    assert!(jump["measured_m"].as_f64().unwrap() > 0.5, "{jump}");

    let skipped: Vec<(&str, &str)> = j["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s["column"].as_str().unwrap(), s["reason"].as_str().unwrap()))
        .collect();
    assert!(
        skipped.contains(&("contact_phase", "text in both files")),
        "{skipped:?}"
    );
    assert!(
        skipped.contains(&("valve_knee_r", "only in the measured file")),
        "{skipped:?}"
    );
    assert!(
        skipped.contains(&("knee_r_force_N", "only in the simulated file")),
        "{skipped:?}"
    );
    assert!(
        skipped.contains(&("foot_r_mode", "only in the simulated file")),
        "{skipped:?}"
    );

    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 12, "{csv}");
    assert!(rows[0].starts_with("column,unit,rms,"), "{}", rows[0]);
    assert!(
        rows.iter().any(|r| r.starts_with("knee_r_pressure_kPa,kPa,0.9")),
        "{csv}"
    );

    let svg = std::fs::read_to_string(out.join("knee_r_pressure_kPa.svg")).unwrap();
    for label in [
        "time (ms, measured clock)",
        "knee r pressure (kPa)",
        "measured",
        "simulated, shifted by +",
    ] {
        assert!(svg.contains(label), "plot lacks {label:?}");
    }
    let mut expected: Vec<String> = LOGGED[1..].iter().map(|c| format!("{c}.svg")).collect();
    expected.extend(["compare.csv".into(), "compare.json".into()]);
    expected.sort();
    assert_eq!(names(&out), expected, "one plot per channel, no temporary files");
    assert!(
        names(&dir).iter().all(|n| !n.starts_with('.')),
        "no staging folder left: {:?}",
        names(&dir)
    );

    assert!(
        stdout.contains("offset +19.9") || stdout.contains("offset +20.0"),
        "{stdout}"
    );
    assert!(stdout.contains("measured(t) ≈ simulated(t − offset)"), "{stdout}");
    assert!(stdout.contains("muscle pressure RMS (kPa): knee_r 0.9"), "{stdout}");
    assert!(stdout.contains("joint angle RMS (deg): knee_r"), "{stdout}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_trajectory_against_itself_aligns_at_zero_with_no_error() {
    let dir = scratch("same");
    let sim = simulated_jump(&dir);
    let out = dir.join("cmp");
    let o = pamkit(&[
        "compare",
        arg(&sim),
        arg(&sim),
        "--columns",
        "*_pressure_kPa,*_angle_rad",
        "--max-offset",
        "50 ms",
        "--out",
        arg(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    assert_eq!(j["offset"]["offset_ms"], 0.0);
    assert_eq!(j["offset"]["max_offset_ms"], 50.0);
    let channels = j["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 9, "four muscles, the tank, four joints");
    for c in channels {
        assert_eq!(c["at_offset"]["rms"], 0.0, "{c}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_fails_naming_the_file_line_and_column() {
    let dir = scratch("bad");
    let good = dir.join("good.csv");
    std::fs::write(&good, "time_s,p_kPa,q_kPa\n0,1,1\n0.001,2,2\n0.002,3,3\n").unwrap();
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "time_s,p_kPa\n0,1\n0.001,abc\n",
            "bad.csv:3:2: \"abc\" in column \"p_kPa\" is not a number",
            &[],
        ),
        (
            "t,p_kPa\n0,1\n0.001,2\n",
            "bad.csv:1: missing column \"time_s\" (the sample time in seconds); the header has: t, p_kPa",
            &[],
        ),
        (
            "p_kPa,time_s\n1,0\n2,0.002\n3,0.001\n",
            "bad.csv:4:2: time_s 0.001 is not after 0.002 (line 3): times must increase strictly",
            &[],
        ),
        (
            "time_s,p_kPa\n0,1\ninf,2\n",
            "bad.csv:3:1: \"inf\" in column \"time_s\" is not a finite number: expected the sample time in seconds",
            &[],
        ),
        (
            "time_s,p_kPa\n0,1\n",
            "bad.csv:2: only one data row: expected at least 2 samples",
            &[],
        ),
        (
            "time_s,r_kPa\n0,1\n0.001,2\n",
            "no numeric column other than time_s is in both files",
            &[],
        ),
        (
            "time_s,p_kPa\n0,1\n0.001,2\n",
            "--columns: \"x_kPa\" is not a column of both files; the common columns are: p_kPa",
            &["--columns", "x_kPa"],
        ),
    ];
    let bad = dir.join("bad.csv");
    let out = dir.join("never");
    for (text, message, extra) in cases {
        std::fs::write(&bad, text).unwrap();
        let mut args = vec!["compare", "bad.csv", "good.csv", "--out", arg(&out)];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_pamkit"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text:?} should fail: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(message), "{text:?}: expected {message:?} in {err}");
        assert!(!out.exists(), "a failed run writes nothing");
    }
    assert_eq!(names(&dir), ["bad.csv", "good.csv"], "no staging folder left");
    std::fs::remove_dir_all(&dir).ok();
}
