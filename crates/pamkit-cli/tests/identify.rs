//! `pamkit identify` end to end: a jump simulated with a known tendon stiffness, tube diameter
//! and damping is the "measurement"; identification from the built-in model recovers them,
//! and the fitted actuation file makes `simulate` jump as high as the measured robot.

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::{arg, pamkit};

/// A fresh, empty folder for one test.
fn scratch(tag: &str) -> PathBuf {
    common::sandbox("identify", tag)
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The built-in actuation with other values for the three parameters the thesis tuned.
fn truth_actuation(dir: &Path) -> PathBuf {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/jumping_robot.toml")).unwrap();
    let edits = [
        ("tendon_stiffness = \"8.2 kN/m\"", "tendon_stiffness = \"10 kN/m\""),
        ("damping = \"0.03 N·m·s/rad\"", "damping = \"0.045 N·m·s/rad\""),
        ("inner_diameter = \"0.1575 in\"", "inner_diameter = \"0.145 in\""),
    ];
    let mut t = text.clone();
    for (from, to) in edits {
        assert!(t.contains(from), "{from}");
        t = t.replace(from, to);
    }
    let p = dir.join("truth.toml");
    std::fs::write(&p, t).unwrap();
    p
}

#[test]
fn a_jump_made_with_known_parameters_gives_them_back_and_the_fitted_file_jumps_as_high() {
    let dir = scratch("recover");
    let truth = truth_actuation(&dir);
    let jump = dir.join("jump");
    let o = pamkit(&["simulate", "--actuation", arg(&truth), "--out", arg(&jump)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("id");
    let o = pamkit(&["identify", "--jumps", arg(&jump), "--out", arg(&out)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}{}", text, String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("tendon_stiffness") && text.contains("95 % interval"),
        "{text}"
    );
    let fit = json(&out.join("identify.json"));
    let want = [
        ("tendon_stiffness", 10_000.0),
        ("tube_diameter", 0.145 * 0.0254),
        ("damping", 0.045),
    ];
    for (p, (name, value)) in fit["parameters"].as_array().unwrap().iter().zip(want) {
        assert_eq!(p["name"], name);
        let v = p["value"].as_f64().unwrap();
        // The measurement ran at the jump's own tolerance (rtol 1e-5), the fit at 1e-8: what
        // is left is that integrator error, far inside the 3 %.
        assert!((v / value - 1.0).abs() < 0.01, "{name}: {v} against {value}");
        assert!(p["ci95"].is_array(), "{p}");
    }
    assert_eq!(fit["unidentifiable"].as_array().unwrap().len(), 0);
    assert!(out.join("fit_knee_r_pressure_kPa.svg").is_file());
    // The fitted file is an actuation file: simulated with it, the robot jumps as high as the
    // "measured" one, within a millimetre.
    let again = dir.join("again");
    let fitted = out.join("fitted_actuation.toml");
    let o = pamkit(&["simulate", "--actuation", arg(&fitted), "--out", arg(&again)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let h = |d: &Path| json(&d.join("summary.json"))["jump_height_m"].as_f64().unwrap();
    let (measured, fitted_h) = (h(&jump), h(&again));
    assert!((measured - fitted_h).abs() < 1e-3, "{measured} m against {fitted_h} m");
    let start = h(&{
        let d = dir.join("start");
        assert!(pamkit(&["simulate", "--out", arg(&d)]).status.success());
        d
    });
    assert!(
        (start - measured).abs() > 0.01,
        "the starting model jumps differently: {start} m"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = scratch("bad");
    let o = pamkit(&["identify", "--jumps", arg(&dir), "--params", "stiffness"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--params") && e.contains("tendon_stiffness"), "{e}");
    let o = pamkit(&["identify", "--jumps", arg(&dir)]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("no measurements") && e.contains("pressure_log.csv"), "{e}");
    let o = pamkit(&["identify", "--jumps", arg(&dir.join("missing"))]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a folder"));
    let o = pamkit(&["identify", "--jumps", arg(&dir), "--bounds", "damping=0.1"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("name=low:high"));
    let _ = std::fs::remove_dir_all(&dir);
}
