//! The `pamkit` binary end to end: outputs obey physics, bad input fails cleanly.

use serde_json::Value;
use std::process::{Command, Output};

const G: f64 = 9.81;
const TOTAL_MASS: f64 = 2.0 * 0.285 + 2.0 * 0.428 + 0.883;

fn pamkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(args)
        .output()
        .expect("run pamkit")
}

fn json(args: &[&str]) -> Value {
    let out = pamkit(args);
    assert!(
        out.status.success(),
        "pamkit {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Runs and must fail with exit code 2 and a one-line message containing every `needle`.
fn fails(args: &[&str], needles: &[&str]) {
    let out = pamkit(args);
    assert_eq!(out.status.code(), Some(2), "pamkit {args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "one-line error expected, got: {err}");
    for n in needles {
        assert!(err.contains(n), "error for {args:?} should mention {n:?}: {err}");
    }
}

#[test]
fn model_show_reports_the_built_in_robot() {
    let v = json(&["model", "show", "--json"]);
    assert!((v["total_mass_kg"].as_f64().unwrap() - TOTAL_MASS).abs() < 1e-12);
    assert!((v["standing_root_height_m"].as_f64().unwrap() - 1.1).abs() < 1e-12);
    assert_eq!(v["dof"], 10);
    // A planar closed chain of 6 bodies and 6 revolute joints: 3(6−1) − 2·6 = 3.
    assert_eq!(v["dof_all_contacts_held"], 3);
    assert_eq!(v["links"].as_array().unwrap().len(), 5);
}

#[test]
fn model_show_reads_the_urdf_too() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/jumping_robot.urdf");
    let v = json(&["model", "show", urdf, "--json"]);
    assert!((v["total_mass_kg"].as_f64().unwrap() - TOTAL_MASS).abs() < 1e-12);
    assert!((v["standing_root_height_m"].as_f64().unwrap() - 1.1).abs() < 1e-12);
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

#[test]
fn forward_dynamics_balances_ground_forces() {
    let v = json(&[
        "dynamics",
        "forward",
        "--pose",
        "crouch:45deg",
        "--torques",
        "knee_r=-2N·m,knee_l=-2.5,hip_r=1",
        "--json",
    ]);
    let a = vec3(&v["com_acceleration_m_s2"]);
    let grf = &v["ground_reaction_N"];
    let fz = grf["foot_r"]["normal_N"].as_f64().unwrap() + grf["foot_l"]["normal_N"].as_f64().unwrap();
    let fx = grf["foot_r"]["tangential_x_N"].as_f64().unwrap() + grf["foot_l"]["tangential_x_N"].as_f64().unwrap();
    assert!(
        (fz - TOTAL_MASS * (G + a[2])).abs() < 1e-9,
        "Σ normal {fz} vs m(g + a_z)"
    );
    assert!((fx - TOTAL_MASS * a[0]).abs() < 1e-9, "Σ tangential {fx} vs m a_x");
    assert!((v["joints"]["knee_r"]["torque_N_m"].as_f64().unwrap() + 2.0).abs() < 1e-12);
}

#[test]
fn forward_dynamics_of_symmetric_crouch_is_symmetric() {
    let v = json(&["dynamics", "forward", "--json"]);
    let j = &v["joints"];
    let acc = |n: &str| j[n]["acceleration_rad_s2"].as_f64().unwrap();
    assert!((acc("knee_r") - acc("knee_l")).abs() < 1e-9);
    assert!((acc("knee_r") + 2.0 * acc("hip_r")).abs() < 1e-9, "knee = 2θ̈, hip = −θ̈");
    assert!(acc("knee_r") > 0.0, "the unpowered crouch deepens");
}

#[test]
fn inverse_dynamics_holds_the_crouch_with_the_weight_on_the_feet() {
    let v = json(&["dynamics", "inverse", "--pose", "crouch:60deg", "--json"]);
    let grf = &v["ground_reaction_N"];
    for foot in ["foot_r", "foot_l"] {
        assert!((grf[foot]["normal_N"].as_f64().unwrap() - TOTAL_MASS * G / 2.0).abs() < 1e-9);
    }
    // Feeding the holding torques back gives no motion.
    let t = |n: &str| v["joints"][n]["torque_N_m"].as_f64().unwrap();
    let torques = format!(
        "knee_r={},knee_l={},hip_r={},hip_l={}",
        t("knee_r"),
        t("knee_l"),
        t("hip_r"),
        t("hip_l")
    );
    let f = json(&[
        "dynamics",
        "forward",
        "--pose",
        "crouch:60deg",
        "--torques",
        &torques,
        "--json",
    ]);
    for n in ["knee_r", "knee_l", "hip_r", "hip_l"] {
        assert!(f["joints"][n]["acceleration_rad_s2"].as_f64().unwrap().abs() < 1e-9);
    }
}

#[test]
fn flight_has_no_ground_forces_and_falls_at_g() {
    let v = json(&[
        "dynamics",
        "forward",
        "--contact",
        "none",
        "--torques",
        "knee_r=3",
        "--json",
    ]);
    assert!(v["ground_reaction_N"].as_object().unwrap().is_empty());
    let a = vec3(&v["com_acceleration_m_s2"]);
    assert!((a[2] + G).abs() < 1e-10 && a[0].abs() < 1e-10);
}

#[test]
fn table_output_names_joints_and_feet() {
    let out = pamkit(&["dynamics", "forward", "--pose", "crouch:30deg"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for n in ["knee_r", "hip_l", "foot_r", "normal z", "crouch 30.0°"] {
        assert!(text.contains(n), "table should mention {n}: {text}");
    }
}

#[test]
fn bad_input_is_a_one_line_error() {
    fails(&["dynamics", "forward", "--torques", "elbow=3"], &["elbow", "knee_r"]);
    fails(
        &["dynamics", "forward", "--pose", "crouch:60 furlong"],
        &["furlong", "angle"],
    );
    fails(
        &["dynamics", "forward", "--torques", "knee_r=3 kg"],
        &["3 kg", "torque"],
    );
    fails(&["dynamics", "forward", "--pose", "crouch:95deg"], &["95.0°"]);
    fails(&["dynamics", "forward", "--contact", "middle"], &["middle", "foot_r"]);
    fails(&["dynamics", "forward", "--pose", "knee_r=30deg"], &["ground"]);
    fails(&["dynamics", "forward", "--velocities", "knee_r=1"], &["joint rates"]);
    fails(
        &["dynamics", "inverse", "--accelerations", "knee_r=5"],
        &["not possible"],
    );
    fails(&["model", "show", "/no/such/robot.sdf"], &["/no/such/robot.sdf"]);
}

#[test]
fn malformed_robot_file_names_line_and_element() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.sdf");
    let sdf = include_str!("../../../models/jumping_robot.sdf").replacen("<mass>0.285</mass>", "<mass>0.2x</mass>", 1);
    let line = sdf.lines().position(|l| l.contains("0.2x")).unwrap() + 1;
    std::fs::write(&path, sdf).unwrap();
    fails(
        &["model", "show", path.to_str().unwrap()],
        &[&format!("bad.sdf:{line}"), "<mass>", "0.2x", "kg"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn demo_writes_its_results() {
    let dir = std::env::temp_dir().join(format!("pamkit-demo-test-{}", std::process::id()));
    let out = pamkit(&["demo", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["model.json", "crouch_hold.json", "summary.json"] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        let _: Value = serde_json::from_str(&text).unwrap();
    }
    for f in [
        "trajectory.csv",
        "animation.html",
        "pressures.svg",
        "joint_angles.svg",
        "torso_height.svg",
        "com_power.svg",
    ] {
        assert!(dir.join(f).exists(), "demo should write {f}");
    }
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["lifted_off"], true, "the demo jump must lift off");
    // The full pipeline: a plan for the largest round target within reach (0.3 m is not),
    // whose hard-valve simulation is the jump written out.
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan/plan.json")).unwrap()).unwrap();
    let target = plan["target_height_m"].as_f64().unwrap();
    let simulated = plan["simulated_height_m"].as_f64().unwrap();
    assert!(
        target < 0.3 && (target * 100.0 - (target * 100.0).round()).abs() < 1e-9,
        "target {target}"
    );
    assert!((simulated - target).abs() < 0.02, "simulated {simulated} for {target}");
    // The jump written out is the plan's valve times simulated with the scenario's Coulomb feet
    // (the planner's own check pins them, as its graph does): a slide just before liftoff
    // changes the height by millimetres.
    let jumped = summary["jump_height_m"].as_f64().unwrap();
    assert_eq!(summary["contact_model"], "coulomb");
    assert!(
        (jumped - simulated).abs() < 0.01,
        "demo jump {jumped} vs plan {simulated}"
    );
    let windows = plan["valves"].as_array().unwrap();
    for (m, w) in summary["muscles"].as_array().unwrap().iter().zip(windows) {
        let events = m["valve_events"].as_array().unwrap();
        assert!(
            (events[0]["time_s"].as_f64().unwrap() - w["open_s"].as_f64().unwrap()).abs() < 1e-12,
            "{m} {w}"
        );
        assert!(
            (events[1]["time_s"].as_f64().unwrap() - w["close_s"].as_f64().unwrap()).abs() < 1e-12,
            "{m} {w}"
        );
    }
    for f in ["schedule.toml", "planned_trajectory.csv", "pressures.svg"] {
        assert!(dir.join("plan").join(f).exists(), "demo should write plan/{f}");
    }
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("planning the thesis' 0.2 m jump"), "{text}");
    assert!((plan["target_height_m"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn flow_is_antisymmetric_and_reports_the_regime() {
    let f = json(&["flow", "--source", "65 psi", "--muscle", "20 psi", "--json"]);
    let r = json(&["flow", "--source", "20 psi", "--muscle", "65 psi", "--json"]);
    let (mf, mr) = (
        f["mass_flow_kg_s"].as_f64().unwrap(),
        r["mass_flow_kg_s"].as_f64().unwrap(),
    );
    assert!(mf > 0.0 && (mf + mr).abs() < 1e-15);
    assert!(f["reynolds"].as_f64().unwrap() > 4000.0);
    assert_eq!(f["regime"], "turbulent");
    let z = json(&["flow", "--source", "30 psi", "--muscle", "30 psi", "--json"]);
    assert_eq!(z["mass_flow_kg_s"].as_f64().unwrap(), 0.0);
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pamkit-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn inflate_writes_a_monotone_step_response() {
    let dir = temp_dir("inflate");
    let out = pamkit(&["inflate", "--duration", "150 ms", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("inflate.csv"));
    assert_eq!(header[0], "time_s");
    assert_eq!(header[1], "muscle_pressure_kPa");
    let mut prev = -1.0;
    for r in &rows {
        assert!(r[1] >= prev - 1e-9, "muscle pressure must rise monotonically");
        assert!(r[1] <= r[2] + 1e-9, "muscle below tank");
        let total = r[4] + r[5];
        assert!((total - (rows[0][4] + rows[0][5])).abs() < 1e-12, "air mass conserved");
        prev = r[1];
    }
    assert!(rows.last().unwrap()[1] > 0.9 * rows[0][2] * 0.9);
    let svg = std::fs::read_to_string(dir.join("inflate.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn force_map_matches_f0_at_rest() {
    let dir = temp_dir("forcemap");
    let out = pamkit(&[
        "muscle",
        "force-map",
        "--pressures",
        "100kPa,300kPa",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("force_map.csv"));
    assert_eq!(header, ["contraction_cm", "force_N_at_100_kPa", "force_N_at_300_kPa"]);
    assert!((rows[0][1] - 196.6409).abs() < 1e-9 && (rows[0][2] - 589.9227).abs() < 1e-3);
    assert!(rows.iter().all(|r| r[1] >= 0.0 && r[2] >= r[1] - 1e-12));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cam_with_zero_slope_is_the_pulley() {
    let dir = temp_dir("cam");
    let out = pamkit(&[
        "cam",
        "--r0",
        "4 cm",
        "--slope",
        "0 cm/rad",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (_, rows) = read_csv(&dir.join("cam.csv"));
    for r in &rows {
        assert!((r[1] - 4.0).abs() < 1e-7 && (r[1] - r[5]).abs() < 1e-7);
        assert!((r[2] - r[6]).abs() < 1e-7);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn actuation_commands_reject_bad_input() {
    fails(&["flow", "--tube-length", "-74 in"], &["--tube-length", "positive"]);
    fails(&["flow", "--source", "65 psx"], &["psx"]);
    fails(&["inflate", "--source", "0 psi"], &["--source", "not above"]);
    fails(&["cam", "--r0", "0 cm", "--slope", "-2 cm/rad"], &["does not exist"]);
    fails(&["muscle", "force-map", "--model", "hill"], &["hill", "mesh_smooth"]);
}

#[test]
fn simulate_writes_a_consistent_trajectory() {
    let dir = temp_dir("simulate");
    let out = pamkit(&[
        "simulate",
        "--valves",
        "all=0:0.15",
        "--source",
        "65 psi",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "time_s",
        "contact_phase",
        "knee_r_angle_rad",
        "knee_r_pressure_kPa",
        "tank_air_mass_kg",
        "com_z_m",
        "foot_r_normal_force_N",
        "torso_z_m",
        "com_power_W",
        "hip_l_moment_arm_cm",
        "knee_l_tendon_stretch_mm",
    ] {
        assert!(header.contains(&col), "column {col} missing");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Rows every millisecond; phases named; the jump ends in flight.
    let t: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    for w in t.windows(2) {
        assert!((w[1] - w[0] - 1e-3).abs() < 1e-9);
    }
    assert_eq!(rows[0][1], "double_support");
    assert_eq!(rows.last().unwrap()[1], "flight");
    // In flight the feet carry nothing.
    for r in rows.iter().filter(|r| r[1] == "flight") {
        assert_eq!(r[col("foot_r_normal_force_N")].parse::<f64>().unwrap(), 0.0);
    }
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let apex = summary["max_torso_height_m"].as_f64().unwrap();
    let z_max = rows
        .iter()
        .map(|r| r[col("torso_z_m")].parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!((apex - z_max).abs() < 2e-3, "summary apex {apex} vs trajectory {z_max}");
    assert!((summary["jump_height_m"].as_f64().unwrap() - (apex - 1.1)).abs() < 1e-9);
    let html = std::fs::read_to_string(dir.join("animation.html")).unwrap();
    assert!(html.contains("id=\"robot\"") && !html.contains("http://") && !html.contains("https://"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_rejects_bad_scenarios() {
    let dir = temp_dir("badscenario");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let s = write("a.toml", "[valves]\nelbow = { open = \"0 s\", close = \"0.1 s\" }\n");
    fails(&["simulate", &s], &["valves.elbow", "knee_r"]);
    let s = write(
        "b.toml",
        "[valves]\nknee = [{ at = \"-1 ms\", action = \"inflate\" }]\n",
    );
    fails(&["simulate", &s], &["valves.knee[0]", "negative"]);
    let s = write("c.toml", "[start]\ncrouch = \"60 furlong\"\n");
    fails(&["simulate", &s], &["start.crouch", "furlong"]);
    let s = write("d.toml", "[valves]\nknee = [{ action = \"inflate\" }]\n");
    fails(&["simulate", &s], &["valves.knee[0].at", "missing"]);
    fails(&["simulate", "--valves", "knee=0:abc"], &["--valves", "abc"]);
    fails(&["simulate", "--source", "-200 kPa"], &["--source"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn design_studies_write_their_evaluations_and_findings() {
    let dir = temp_dir("design");
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let run = |args: &[&str]| {
        let out = pamkit(args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&["design", "stiffness", "--points", "4", "--out", &d("stiffness")]);
    let s: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("stiffness/summary.json")).unwrap()).unwrap();
    assert_eq!(s["evaluations"], 16);
    // 10 N/cm tendons do not lift off; the stiffest corner jumps highest (thesis §6.3.1).
    assert_eq!(s["findings"][2]["verdict"], "agrees");
    assert_eq!(s["findings"][0]["verdict"], "agrees");
    let csv = std::fs::read_to_string(dir.join("stiffness/stiffness.csv")).unwrap();
    assert_eq!(csv.lines().count(), 17);
    assert!(csv.starts_with("hip_tendon_stiffness_N_m,knee_tendon_stiffness_N_m,lifted_off,jump_height_m"));
    run(&["design", "pulley", "--points", "3", "--out", &d("pulley")]);
    run(&["design", "timing", "--points", "3", "--out", &d("timing")]);
    run(&[
        "design",
        "cam",
        "--particles",
        "6",
        "--iterations",
        "2",
        "--out",
        &d("cam"),
    ]);
    let c: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("cam/summary.json")).unwrap()).unwrap();
    assert_eq!(c["evaluations"], 12);
    for f in [
        "pulley/pulley.svg",
        "timing/timing.svg",
        "cam/cam.svg",
        "stiffness/stiffness.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_resumed_swarm_ends_where_an_uninterrupted_one_does() {
    let dir = temp_dir("resume");
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let ok = |args: &[&str]| assert!(pamkit(args).status.success(), "{args:?}");
    ok(&[
        "design",
        "cam",
        "--particles",
        "8",
        "--iterations",
        "4",
        "--seed",
        "5",
        "--out",
        &d("full"),
    ]);
    ok(&[
        "design",
        "cam",
        "--particles",
        "8",
        "--iterations",
        "2",
        "--seed",
        "5",
        "--checkpoint",
        &d("ck.json"),
        "--out",
        &d("a"),
    ]);
    ok(&[
        "design",
        "cam",
        "--particles",
        "8",
        "--iterations",
        "4",
        "--seed",
        "5",
        "--resume",
        &d("ck.json"),
        "--out",
        &d("b"),
    ]);
    let best = |p: &str| -> Value {
        serde_json::from_str::<Value>(&std::fs::read_to_string(dir.join(p)).unwrap()).unwrap()["best"].clone()
    };
    assert_eq!(best("full/summary.json"), best("b/summary.json"));
    // A checkpoint of another study or seed is refused.
    fails(
        &[
            "design",
            "cam",
            "--particles",
            "8",
            "--iterations",
            "4",
            "--seed",
            "6",
            "--resume",
            &d("ck.json"),
            "--out",
            &d("c"),
        ],
        &["seed"],
    );
    fails(
        &[
            "design",
            "combined",
            "--particles",
            "8",
            "--iterations",
            "4",
            "--seed",
            "5",
            "--resume",
            &d("ck.json"),
            "--out",
            &d("c"),
        ],
        &["cam"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sharded_sweeps_merge_into_the_unsharded_result() {
    let dir = temp_dir("shards");
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let ok = |args: &[&str]| assert!(pamkit(args).status.success(), "{args:?}");
    for i in 0..3 {
        ok(&[
            "design",
            "pulley",
            "--points",
            "7",
            "--shard",
            &format!("{i}/3"),
            "--out",
            &d("parts"),
        ]);
    }
    let parts: Vec<String> = (0..3).map(|i| d(&format!("parts/pulley.part-{i}-of-3.json"))).collect();
    let merged = d("merged");
    let mut args = vec!["design", "merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", merged.as_str()]);
    ok(&args);
    ok(&["design", "pulley", "--points", "7", "--out", &d("direct")]);
    let read = |p: &str| std::fs::read_to_string(dir.join(p)).unwrap();
    assert_eq!(read("merged/pulley.csv"), read("direct/pulley.csv"));
    assert_eq!(read("merged/summary.json"), read("direct/summary.json"));
    fails(&["design", "merge", &parts[0], &parts[2]], &["missing"]);
    fails(&["design", "pulley", "--shard", "3/3"], &["shard 3"]);
    fails(&["design", "pulley", "--shard", "two"], &["i/n"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_study_file_drives_the_general_swarm() {
    let dir = temp_dir("psofile");
    let study = include_str!("../../../models/example_study.toml")
        .replace("particles = 200", "particles = 6")
        .replace("iterations = 20", "iterations = 2");
    let path = dir.join("study.toml");
    std::fs::write(&path, &study).unwrap();
    let out = dir.join("out");
    let o = pamkit(&["design", "pso", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["evaluations"], 12);
    let d = &s["best_design"];
    let r = d["knee_pulley_radius_m"].as_f64().unwrap();
    assert!((0.02..=0.08).contains(&r), "the design respects its bounds: {r}");
    assert!(s["best"]["peak_pressure_kPa"].as_f64().unwrap() <= 450.0 || s["best"]["feasible"] == false);
    let bad = |from: &str, to: &str, needle: &str| {
        std::fs::write(&path, study.replace(from, to)).unwrap();
        fails(
            &["design", "pso", path.to_str().unwrap(), "--out", out.to_str().unwrap()],
            &[needle],
        );
    };
    bad("\"pulley_radius\"", "\"gear_ratio\"", "variable[0].parameter");
    bad("min = \"2 cm\"", "min = \"2 furlong\"", "furlong");
    bad("joints = \"knees\"", "joints = \"elbows\"", "elbows");
    bad("objective = \"jump_height\"", "objective = \"fun\"", "objective");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn knee_exoskeleton_study_compares_pulley_and_levers() {
    let dir = temp_dir("exo");
    let o = pamkit(&["design", "knee-exo", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // A pulley's torque is largest at 90° flexion; the 0° lever beats it over 20°–0° (thesis §6.1).
    assert_eq!(s["findings"][0]["verdict"], "agrees");
    let pulley = s["pulley"]["mean_torque_20_to_0_N_m"].as_f64().unwrap();
    let best = s["best"]["mean_torque_20_to_0_N_m"].as_f64().unwrap();
    assert!(best > pulley);
    assert!(dir.join("knee_exo_by_angle.svg").exists() && dir.join("knee_exo.svg").exists());
    fails(&["design", "knee-exo", "--pressure", "0 psi"], &["--pressure"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn swarm_restarts_split_into_shards_and_merge() {
    let dir = temp_dir("swarmshards");
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let ok = |args: &[&str]| assert!(pamkit(args).status.success(), "{args:?}");
    let common = ["--particles", "6", "--iterations", "2", "--restarts", "3"];
    for i in 0..2 {
        let shard = format!("{i}/2");
        let out = d("parts");
        let mut args = vec!["design", "combined"];
        args.extend(common);
        args.extend(["--shard", shard.as_str(), "--out", out.as_str()]);
        ok(&args);
    }
    let (p0, p1, merged) = (
        d("parts/combined.swarm-part-0-of-2.json"),
        d("parts/combined.swarm-part-1-of-2.json"),
        d("merged"),
    );
    ok(&["design", "merge", &p0, &p1, "--out", &merged]);
    let direct = d("direct");
    let mut args = vec!["design", "combined"];
    args.extend(common);
    args.extend(["--out", direct.as_str()]);
    ok(&args);
    let best = |p: &str| -> Value {
        serde_json::from_str::<Value>(&std::fs::read_to_string(dir.join(p)).unwrap()).unwrap()["best"].clone()
    };
    assert_eq!(best("merged/summary.json"), best("direct/summary.json"));
    fails(&["design", "merge", &p0], &["missing"]);
    fails(
        &["design", "cam", "--restarts", "2", "--checkpoint", &d("ck.json")],
        &["--restarts"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn calibration_pipeline_runs_end_to_end_and_bad_data_fails_cleanly() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-calib-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = |p: &str| dir.join(p).display().to_string();
    assert!(pamkit(&["calib", "synth", "--out", &d("bench")]).status.success());
    let muscles: Vec<String> = (1..=4)
        .map(|k| d(&format!("bench/muscle{k}_blocked_force.csv")))
        .collect();
    let fit_dir = d("fit");
    let mut args = vec!["calib", "fit-sensor", "--out", &fit_dir];
    args.extend(muscles.iter().map(String::as_str));
    let out = pamkit(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cal = d("fit/calibration.toml");
    let log = d("bench/arm_ellipse_8cms.csv");
    let out = pamkit(&["estimate", "arm", &log, "--calibration", &cal, "--out", &d("est")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("est/errors.json")).unwrap()).unwrap();
    let mean_cm = v["logs"][0]["position_error_cm"]["mean"].as_f64().unwrap();
    assert!(mean_cm > 0.1 && mean_cm < 2.5, "mean position error {mean_cm} cm");

    std::fs::write(dir.join("bad.csv"), "time_s,trial,m1_length_V\n0,1,abc\n").unwrap();
    fails(
        &["estimate", "arm", &d("bad.csv"), "--calibration", &cal],
        &["bad.csv:2:3:", "\"abc\"", "m1_length_V"],
    );
    std::fs::write(dir.join("short.csv"), "time_s,trial,m1_length_V\n0,1,1\n").unwrap();
    fails(
        &["estimate", "arm", &d("short.csv"), "--calibration", &cal],
        &["short.csv", "m1_pressure_<unit>"],
    );
    fails(
        &["estimate", "arm", &log, "--calibration", &d("bench/mesh_volume.csv")],
        &["mesh_volume.csv"],
    );
    fails(
        &["calib", "fit-force", &d("bench/mesh_volume.csv")],
        &["missing column \"pressure_<unit>\""],
    );
}

#[test]
fn a_planned_schedule_simulates_to_its_target() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-ok-{}", std::process::id()));
    let out = pamkit(&["plan", "--height", "11 cm", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert!((plan["target_height_m"].as_f64().unwrap() - 0.11).abs() < 1e-12);
    assert!((plan["simulated_height_m"].as_f64().unwrap() - 0.11).abs() < 0.005);
    // schedule.toml is accepted by `simulate --schedule` and jumps as the plan says.
    let sim_dir = dir.join("sim");
    let sim = pamkit(&[
        "simulate",
        "--schedule",
        dir.join("schedule.toml").to_str().unwrap(),
        "--out",
        sim_dir.to_str().unwrap(),
    ]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(sim_dir.join("summary.json")).unwrap()).unwrap();
    let jumped = summary["jump_height_m"].as_f64().unwrap();
    assert!((jumped - 0.11).abs() < 0.005, "simulate --schedule jumps {jumped}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_scenario_plan_table_gives_the_target_and_the_command_line_overrides_it() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("jump.toml");
    let valves = "[valves]\nall = { open = \"0 s\", close = \"150 ms\" }\n";
    std::fs::write(
        &scenario,
        format!("{valves}[plan]\nheight = \"12 cm\"\nmaneuver = \"squat\"\n"),
    )
    .unwrap();
    let (s, out) = (scenario.to_str().unwrap(), dir.join("plan"));
    let run = pamkit(&["plan", s, "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let target = |d: &std::path::Path| -> f64 {
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(d.join("plan.json")).unwrap()).unwrap();
        plan["target_height_m"].as_f64().unwrap()
    };
    assert!((target(&out) - 0.12).abs() < 1e-12);
    let over = dir.join("over");
    let run = pamkit(&["plan", s, "--height", "0.11", "--out", over.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!((target(&over) - 0.11).abs() < 1e-12);
    // A distance in the table makes it a forward jump.
    std::fs::write(&scenario, format!("{valves}[plan]\ndistance = \"10 cm\"\n")).unwrap();
    let ahead = dir.join("ahead");
    let run = pamkit(&["plan", s, "--out", ahead.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(ahead.join("plan.json")).unwrap()).unwrap();
    assert!((plan["travel"]["target_m"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    std::fs::write(&scenario, valves).unwrap();
    fails(&["plan", s, "--out", over.to_str().unwrap()], &["--height", "[plan]"]);
    std::fs::write(&scenario, "[plan]\nmaneuver = \"backflip\"\n").unwrap();
    fails(
        &["plan", s, "--height", "0.1"],
        &["plan.maneuver", "countermovement", "double-jump"],
    );
    // The table's double jump takes its second height from the table too.
    std::fs::write(&scenario, "[plan]\nmaneuver = \"double-jump\"\nsecond = \"0.1 m\"\n").unwrap();
    fails(
        &["plan", s, "--out", over.to_str().unwrap()],
        &["--maneuver double-jump", "give both"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_forward_plan_travels_its_distance_and_goals_must_fit_the_maneuver() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-forward-{}", std::process::id()));
    let out = dir.join("plan");
    let run = pamkit(&["plan", "--goal", "distance=15 cm", "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("plan for a 0.150 m forward jump"), "{text}");
    assert!(text.contains("30 Hermite–Simpson intervals per phase"), "{text}");
    assert!(
        text.contains("with the scenario's feet (Coulomb μ = 0.9): jumps ") && text.contains("m by its touchdown"),
        "{text}"
    );
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert!((plan["travel"]["target_m"].as_f64().unwrap() - 0.15).abs() < 1e-12);
    assert!((plan["travel"]["simulated_m"].as_f64().unwrap() - 0.15).abs() < 0.005);
    assert!(out.join("torso_travel.svg").exists());
    let csv = std::fs::read_to_string(out.join("planned_trajectory.csv")).unwrap();
    assert!(csv.starts_with("time_s,torso_height_m,torso_x_m,"), "{csv}");
    // Its schedule, simulated with the scenario's Coulomb feet to the landing.
    let sim = dir.join("sim");
    let run = pamkit(&[
        "simulate",
        "--schedule",
        out.join("schedule.toml").to_str().unwrap(),
        "--end",
        "landing",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    let travel = summary["flights"][0]["torso_travel_at_touchdown_m"][0]
        .as_f64()
        .unwrap();
    assert!((travel - 0.15).abs() < 0.02, "simulate --schedule travels {travel} m");
    // The plan's landing check is that schedule run on to rest: the same outcome and time.
    let rest = dir.join("rest");
    let run = pamkit(&[
        "simulate",
        "--schedule",
        out.join("schedule.toml").to_str().unwrap(),
        "--end",
        "rest",
        "--time-limit",
        "3 s",
        "--out",
        rest.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(rest.join("summary.json")).unwrap()).unwrap();
    let landing = &plan["landing"];
    assert_eq!(landing["outcome"], summary["landing"]["outcome"], "{landing}");
    assert_eq!(landing["outcome"], "fallen", "{landing}");
    let (planned, simulated) = (
        landing["end_s"].as_f64().unwrap(),
        summary["end_time_s"].as_f64().unwrap(),
    );
    assert!((planned - simulated).abs() < 1e-9, "{planned} vs {simulated} s");
    // The plan folder holds that run too, as simulate writes it.
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("landing/summary.json")).unwrap()).unwrap();
    assert!(
        (written["end_time_s"].as_f64().unwrap() - planned).abs() < 1e-9,
        "{written}"
    );
    assert!(out.join("landing/animation.html").exists() && out.join("landing/trajectory.csv").exists());
    assert!(text.contains(&format!("then falls at {planned:.3} s")), "{text}");
    let o = dir.join("bad");
    let o = o.to_str().unwrap();
    fails(
        &["plan", "--maneuver", "forward", "--out", o],
        &["distance", "--goal distance=0.2"],
    );
    fails(
        &["plan", "--maneuver", "squat", "--goal", "distance=0.2", "--out", o],
        &["--goal distance=0.2", "--maneuver forward"],
    );
    fails(
        &["plan", "--maneuver", "forward", "--height", "0.2", "--out", o],
        &["no distance"],
    );
    fails(
        &["plan", "--goal", "height=0.2", "--height", "0.2", "--out", o],
        &["given twice"],
    );
    fails(
        &["plan", "--goal", "clearance=0.1", "--out", o],
        &["unknown goal", "height, distance, second or land"],
    );
    fails(
        &["plan", "--goal", "height=0.15", "--goal", "second=0.1", "--out", o],
        &["--goal second=0.1", "--maneuver double-jump"],
    );
    fails(
        &["plan", "--maneuver", "double-jump", "--goal", "height=0.15", "--out", o],
        &["--maneuver double-jump", "--goal second=0.10"],
    );
    fails(
        &[
            "plan",
            "--maneuver",
            "double-jump",
            "--goal",
            "distance=0.2",
            "--goal",
            "second=0.1",
            "--out",
            o,
        ],
        &["--maneuver double-jump", "not a distance"],
    );
    fails(
        &["plan", "--maneuver", "double-jump", "--goal", "second=-1", "--out", o],
        &["--goal second=-1", "positive length"],
    );
    fails(
        &["plan", "--goal", "land=yes", "--out", o],
        &["--goal land=yes", "expected a time"],
    );
    fails(
        &["plan", "--goal", "land=-1s", "--out", o],
        &["--goal land=-1s", "positive time"],
    );
    fails(
        &["plan", "--goal", "land", "--out", o],
        &["--goal land", "no target height"],
    );
    fails(
        &[
            "plan",
            "--goal",
            "land",
            "--height",
            "0.15",
            "--maneuver",
            "forward",
            "--out",
            o,
        ],
        &["--goal land", "no distance for the forward jump"],
    );
    fails(
        &[
            "plan", "--goal", "land", "--goal", "land=1s", "--height", "0.15", "--out", o,
        ],
        &["given twice"],
    );
    fails(
        &[
            "plan",
            "--goal",
            "land",
            "--height",
            "0.15",
            "--maneuver",
            "countermovement",
            "--out",
            o,
        ],
        &["squat or a forward jump", "--maneuver countermovement"],
    );
    fails(
        &[
            "plan",
            "--goal",
            "land",
            "--goal",
            "distance=0.2",
            "--maneuver",
            "squat",
            "--out",
            o,
        ],
        &["--goal land", "forward jump's goal"],
    );
    fails(&["plan", "--goal", "distance", "--out", o], &["KEY=VALUE"]);
    fails(&["plan", "--goal", "distance=0", "--out", o], &["non-zero"]);
    fails(
        &["plan", "--goal", "distance=2 kg", "--out", o],
        &["--goal distance=2 kg"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_builtin_actuation_by_name_is_the_models_file() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-builtin-act-{}", std::process::id()));
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/jumping_biarticular.toml");
    let height = |act: &str, out: &str| -> f64 {
        let out = dir.join(out);
        let run = pamkit(&["simulate", "--actuation", act, "--out", out.to_str().unwrap()]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["muscles"].as_array().unwrap().len(), 6);
        s["jump_height_m"].as_f64().unwrap()
    };
    assert_eq!(height("builtin:jumping_biarticular", "a"), height(models, "b"));
    fails(
        &[
            "simulate",
            "--actuation",
            "builtin:tripod",
            "--out",
            dir.join("c").to_str().unwrap(),
        ],
        &["builtin:tripod", "builtin:jumping_biarticular"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_output_path_that_is_a_file_fails_before_any_planning() {
    let file = std::env::temp_dir().join(format!("pamkit-cli-out-file-{}", std::process::id()));
    std::fs::write(&file, "not a folder").unwrap();
    let f = file.to_str().unwrap();
    // "is a file" comes only from the check before the first computation.
    fails(&["demo", "--out", f], &["--out", f, "is a file"]);
    fails(&["plan", "--height", "0.12", "--out", f], &["--out", "is a file"]);
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "not a folder",
        "the file is untouched"
    );
    std::fs::remove_file(&file).ok();
}

#[test]
fn plan_takes_an_actuation_file_like_simulate() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-act-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = include_str!("../../../models/jumping_robot.toml");
    let stronger = base.replace("pressure = \"65 psi\"", "pressure = \"75 psi\"");
    assert_ne!(stronger, base, "the tank pressure line is in the file");
    let act = dir.join("stronger.toml");
    std::fs::write(&act, stronger).unwrap();
    let (a, out) = (act.to_str().unwrap(), dir.join("plan"));
    let o = pamkit(&[
        "plan",
        "--height",
        "0.12",
        "--actuation",
        a,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert!((plan["simulated_height_m"].as_f64().unwrap() - 0.12).abs() < 0.005);
    // The stronger tank reaches the same height with shorter valve windows than the built-in one.
    let default_out = dir.join("default");
    assert!(
        pamkit(&["plan", "--height", "0.12", "--out", default_out.to_str().unwrap()])
            .status
            .success()
    );
    let default: Value =
        serde_json::from_str(&std::fs::read_to_string(default_out.join("plan.json")).unwrap()).unwrap();
    let open_time =
        |p: &Value| p["valves"][0]["close_s"].as_f64().unwrap() - p["valves"][0]["open_s"].as_f64().unwrap();
    assert!(
        open_time(&plan) < open_time(&default),
        "{} vs {}",
        open_time(&plan),
        open_time(&default)
    );
    // The schedule jumps as planned only with the same actuation file.
    let sim = dir.join("sim");
    let schedule = out.join("schedule.toml");
    let args = [
        "simulate",
        "--schedule",
        schedule.to_str().unwrap(),
        "--actuation",
        a,
        "--out",
    ];
    let mut with = args.to_vec();
    with.push(sim.to_str().unwrap());
    assert!(pamkit(&with).status.success());
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    assert!((summary["jump_height_m"].as_f64().unwrap() - 0.12).abs() < 0.005);
    fails(
        &["plan", "--height", "0.12", "--actuation", "/nonexistent/act.toml"],
        &["/nonexistent/act.toml"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unreachable_jump_fails_with_the_best_height_found() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-{}", std::process::id()));
    let out = dir.display().to_string();
    fails(
        &[
            "plan",
            "--height",
            "0.8 m",
            "--intervals-per-phase",
            "6",
            "--max-iterations",
            "15",
            "--out",
            &out,
        ],
        &[
            "no plan reaches 0.800 m",
            "the closest reachable height is",
            "the planning horizon (400 ms)",
            "simulates to",
            "remaining error by factor family: goal",
        ],
    );
    assert!(dir.join("plan.json").exists(), "the best attempt is still written");
    fails(&["plan", "--height", "-1"], &["--height"]);
}

#[test]
fn a_plan_keeps_every_valve_window_of_the_scenario_and_writes_them_all() {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-plan-windows-{}", std::process::id()));
    let out = dir.join("plan");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/reinflate_plan.toml");
    let run = pamkit(&["plan", scenario, "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("plan for a 0.150 m jump"), "{text}");
    let line = text.lines().find(|l| l.trim_start().starts_with("knee_r")).unwrap();
    assert!(
        line.contains("inflate 0.0–") && line.contains(", vent ") && line.matches("inflate").count() == 2,
        "{line}"
    );
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    let windows = plan["valves"][0]["windows"].as_array().unwrap();
    let actions: Vec<&str> = windows.iter().map(|w| w["action"].as_str().unwrap()).collect();
    assert_eq!(actions, ["inflate", "vent", "inflate"]);
    assert_eq!(plan["valves"][0]["open_s"], windows[0]["open_s"]);
    // schedule.toml has every event; simulated with the scenario's feet it jumps as the plan's
    // own check on those feet did.
    let sched = std::fs::read_to_string(out.join("schedule.toml")).unwrap();
    assert_eq!(
        sched
            .lines()
            .find(|l| l.starts_with("knee_r"))
            .unwrap()
            .matches("action")
            .count(),
        6
    );
    let sim = dir.join("sim");
    let run = pamkit(&[
        "simulate",
        "--schedule",
        out.join("schedule.toml").to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    let h = summary["jump_height_m"].as_f64().unwrap();
    let feet = plan["on_scenario_feet"]["jump_height_m"].as_f64().unwrap();
    assert!(
        (h - feet).abs() < 1e-6,
        "simulate --schedule jumps {h} m, the plan's check {feet} m"
    );
    // That schedule.toml starts the next plan, windows and all.
    let again = dir.join("again");
    let run = pamkit(&[
        "plan",
        "--schedule",
        out.join("schedule.toml").to_str().unwrap(),
        "--height",
        "0.2",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("plan for a 0.200 m jump"), "{text}");
    let line = text.lines().find(|l| l.trim_start().starts_with("hip_l")).unwrap();
    assert!(
        line.contains(", vent ") && line.matches("inflate").count() == 2,
        "{line}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `pamkit plan ARGS` on the stopped robot into a fresh folder named `name`, which must find
/// its plan, then `pamkit simulate` of the schedule.toml it wrote, to rest by `limit`: the
/// plan's stdout, its plan.json and the simulation's summary.json. The written schedule reads
/// back to the same bits, so the simulation must land at the plan's own rest time.
fn stopped_land_plan_resimulated(name: &str, args: &[&str], limit: &str) -> (String, Value, Value) {
    let dir = std::env::temp_dir().join(format!("pamkit-cli-{name}-{}", std::process::id()));
    let out = dir.join("plan");
    let mut full = vec!["plan"];
    full.extend_from_slice(args);
    full.extend(["--actuation", "builtin:jumping_stops", "--out", out.to_str().unwrap()]);
    let run = pamkit(&full);
    let text = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(run.status.success(), "{text}{}", String::from_utf8_lossy(&run.stderr));
    assert!(
        text.contains("at rest and upright") && text.contains(": found"),
        "{text}"
    );
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["met"], true, "{plan}");
    assert!(out.join("landing/animation.html").exists());
    let check = dir.join("check");
    let sim = pamkit(&[
        "simulate",
        "--schedule",
        out.join("schedule.toml").to_str().unwrap(),
        "--actuation",
        "builtin:jumping_stops",
        "--end",
        "rest",
        "--time-limit",
        limit,
        "--out",
        check.to_str().unwrap(),
    ]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(check.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["landing"]["outcome"], "landed", "{summary}");
    let end = plan["end_s"].as_f64().unwrap();
    assert!(
        (summary["end_time_s"].as_f64().unwrap() - end).abs() < 1e-9,
        "{summary}"
    );
    std::fs::remove_dir_all(&dir).ok();
    (text, plan, summary)
}

#[test]
fn a_land_plan_on_the_stopped_robot_lands_by_its_deadline_as_simulate_runs_it() {
    let (_, plan, _) = stopped_land_plan_resimulated("land", &["--goal", "land", "--height", "0.15"], "2s");
    assert!(plan["end_s"].as_f64().unwrap() <= 1.5, "{plan}");
    assert!((plan["jump_height_m"].as_f64().unwrap() - 0.15).abs() <= 0.01, "{plan}");
}

#[test]
fn a_double_jump_on_the_stopped_robot_flies_twice_and_lands_as_simulate_runs_it() {
    let args = [
        "--maneuver",
        "double-jump",
        "--goal",
        "height=15cm",
        "--goal",
        "second=10cm",
    ];
    let (text, plan, summary) = stopped_land_plan_resimulated("double", &args, "3.5s");
    assert!(text.contains("double-jump plan for 0.150 m then 0.100 m"), "{text}");
    assert_eq!(plan["goal"]["kind"], "double-jump", "{plan}");
    let flights = plan["flights"].as_array().unwrap();
    for (f, h) in flights.iter().zip([0.15, 0.10]) {
        assert!((f["jump_height_m"].as_f64().unwrap() - h).abs() <= 0.02, "{plan}");
    }
    assert!(plan["end_s"].as_f64().unwrap() <= 3.0, "{plan}");
    assert!(summary["flights"].as_array().unwrap().len() >= 2, "{summary}");
}

#[test]
fn a_forward_land_plan_on_the_stopped_robot_travels_and_lands_as_simulate_runs_it() {
    let (text, plan, summary) =
        stopped_land_plan_resimulated("forward-land", &["--goal", "distance=20cm", "--goal", "land"], "2s");
    assert!(
        text.contains("0.200 m forward jump") && text.contains("travels"),
        "{text}"
    );
    assert_eq!(plan["goal"]["kind"], "forward", "{plan}");
    assert!((plan["travel_m"].as_f64().unwrap() - 0.2).abs() <= 0.02, "{plan}");
    assert!(plan["end_s"].as_f64().unwrap() <= 1.5, "{plan}");
    let travel = summary["flights"][0]["torso_travel_at_touchdown_m"][0]
        .as_f64()
        .unwrap();
    assert!((travel - plan["travel_m"].as_f64().unwrap()).abs() < 1e-9, "{summary}");
}
