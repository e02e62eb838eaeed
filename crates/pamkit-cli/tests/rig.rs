//! `pamkit run` against `pamkit rig emulate` on a pseudo-terminal: the whole hardware loop
//! without hardware.

#![cfg(unix)]

use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn pamkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(args)
        .output()
        .expect("run pamkit")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pamkit-rig-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A running emulator and its device path (killed when dropped).
struct Emulator {
    child: Child,
    path: String,
    console: Arc<Mutex<Vec<String>>>,
}

impl Emulator {
    fn start(args: &[&str]) -> Emulator {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
            .args(["rig", "emulate"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start the emulator");
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let path = lines.next().unwrap().unwrap();
        assert!(path.starts_with("/dev/"), "{path}");
        let banner = lines.next().unwrap().unwrap();
        assert!(banner.contains("4 valves, 5 sensors"), "{banner}");
        // Keep reading so the emulator never blocks on a full pipe.
        let console = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&console);
        std::thread::spawn(move || {
            for line in lines.map_while(Result::ok) {
                sink.lock().unwrap().push(line);
            }
        });
        Emulator { child, path, console }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn schedule(dir: &std::path::Path) -> String {
    let p = dir.join("schedule.toml");
    std::fs::write(&p, "[valves]\nall = { open = \"0 ms\", close = \"150 ms\" }\n").unwrap();
    p.display().to_string()
}

#[test]
fn a_run_on_the_emulator_logs_the_simulated_pressures_delayed_by_the_thesis_filter() {
    let dir = temp_dir("run");
    let sched = schedule(&dir);
    let mut emu = Emulator::start(&["--once", "--noise", "0.5 kPa"]);
    let out = dir.join("run");
    let run = pamkit(&[
        "run",
        "--port",
        &emu.path,
        "--schedule",
        &sched,
        "--yes",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        text.contains("channel 0 (knee_r): inflate at 0.000 ms, seal at 150.000 ms"),
        "{text}"
    );
    assert!(text.contains("done: 76 samples, 0 dropped"), "{text}");
    assert!(
        emu.child.wait().unwrap().success(),
        "--once ends the emulator after the run"
    );
    let log = std::fs::read_to_string(out.join("pressure_log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert_eq!(
        header,
        "time_s,knee_r_pressure_kPa,hip_r_pressure_kPa,hip_l_pressure_kPa,knee_l_pressure_kPa,tank_pressure_kPa,valve_knee_r,valve_hip_r,valve_hip_l,valve_knee_l"
    );
    assert_eq!(log.lines().count(), 77);
    let run_json: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run_json["status"], "done");
    assert_eq!(run_json["samples_dropped"], 0);
    assert!(out.join("pressure_log.svg").exists());

    // The same schedule simulated; compare finds the 20-tap FIR's delay, 9.5 samples = 95 ms.
    let sim = dir.join("sim");
    let s = pamkit(&["simulate", "--schedule", &sched, "--out", sim.to_str().unwrap()]);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let cmp_dir = dir.join("compare");
    let c = pamkit(&[
        "compare",
        out.join("pressure_log.csv").to_str().unwrap(),
        sim.join("trajectory.csv").to_str().unwrap(),
        "--out",
        cmp_dir.to_str().unwrap(),
    ]);
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let cmp: Value = serde_json::from_str(&std::fs::read_to_string(cmp_dir.join("compare.json")).unwrap()).unwrap();
    let offset_ms = cmp["offset"]["offset_ms"].as_f64().unwrap_or_else(|| panic!("{cmp}"));
    assert!((offset_ms - 95.0).abs() < 3.0, "offset {offset_ms} ms");
    // Aligned, the log is the simulation smoothed by the filter: a few kPa against the
    // 100 kPa of the unaligned error.
    let aligned = cmp["groups"]["mean_muscle_pressure_rms_kPa"].as_f64().unwrap();
    let at_zero = cmp["channels"][0]["at_zero_offset"]["rms"].as_f64().unwrap();
    assert!(
        aligned < 5.0 && at_zero > 50.0,
        "{aligned} kPa aligned, {at_zero} kPa at zero offset"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_dry_run_arms_without_firing_and_a_refusal_fires_nothing() {
    let dir = temp_dir("dry");
    let sched = schedule(&dir);
    // The robot as a URDF file instead of the built-in SDF: the same four muscles.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/jumping_robot.urdf");
    let emu = Emulator::start(&["--robot", urdf]);
    let out = dir.join("never");
    let dry = pamkit(&[
        "run",
        "--port",
        &emu.path,
        "--schedule",
        &sched,
        "--dry-run",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(dry.status.success(), "{}", String::from_utf8_lossy(&dry.stderr));
    assert!(String::from_utf8_lossy(&dry.stdout).contains("disarmed without firing"));
    assert!(!out.exists(), "a dry run writes nothing");

    // Without --yes the run asks; "n" disarms, exit 2, nothing written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args([
            "run",
            "--port",
            &emu.path,
            "--schedule",
            &sched,
            "--out",
            out.to_str().unwrap(),
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Answer after the watchdog would have tripped: the host must keep it fed while asking.
    std::thread::sleep(Duration::from_millis(600));
    child.stdin.take().unwrap().write_all(b"n\n").unwrap();
    let no = child.wait_with_output().unwrap();
    assert_eq!(no.status.code(), Some(2));
    let err = String::from_utf8_lossy(&no.stderr);
    assert!(
        err.contains("Type y and Enter to fire") && err.contains("not fired"),
        "{err}"
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_port_and_a_bad_rate_are_clear_errors() {
    let dir = temp_dir("bad");
    let sched = schedule(&dir);
    let out = dir.join("o");
    let r = pamkit(&[
        "run",
        "--port",
        "/dev/pamkit-no-such-port",
        "--schedule",
        &sched,
        "--yes",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("cannot open the serial port /dev/pamkit-no-such-port"),
        "{err}"
    );
    let r = pamkit(&[
        "run",
        "--port",
        "/dev/null",
        "--schedule",
        &sched,
        "--sample-rate",
        "5000",
    ]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--sample-rate: 5000 Hz: expected 1 to 1000 Hz"));
    let r = pamkit(&["rig", "emulate", "--noise", "-1 kPa"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("--noise"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_c_aborts_the_run_the_controller_vents_and_what_arrived_is_kept() {
    let dir = temp_dir("abort");
    let p = dir.join("long.toml");
    std::fs::write(&p, "[valves]\nall = { open = \"0 ms\", close = \"1500 ms\" }\n").unwrap();
    let emu = Emulator::start(&[]);
    let out = dir.join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args([
            "run",
            "--port",
            &emu.path,
            "--schedule",
            p.to_str().unwrap(),
            "--yes",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let r = child.wait_with_output().unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("aborted by the host (Ctrl-C)"));
    assert!(String::from_utf8_lossy(&r.stderr).contains("aborting: the controller vents every muscle"));
    let run_json: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run_json["status"], "aborted");
    let rows = std::fs::read_to_string(out.join("pressure_log.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    // About 0.6 s at 100 Hz arrived before Ctrl-C, far short of the 2.1 s run.
    assert!((20..150).contains(&rows), "{rows} rows");
    std::thread::sleep(Duration::from_millis(100));
    let console = emu.console.lock().unwrap().join("\n");
    assert!(console.contains("fault: aborted by the host"), "{console}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unfiltered_the_comparison_with_the_simulation_is_the_injected_noise() {
    let dir = temp_dir("noise");
    let sched = schedule(&dir);
    // At 1 kHz over the default 115,200-baud line.
    let mut emu = Emulator::start(&["--once", "--noise", "2 kPa", "--seed", "7"]);
    let out = dir.join("run");
    let run = pamkit(&[
        "run",
        "--port",
        &emu.path,
        "--schedule",
        &sched,
        "--yes",
        "--no-filter",
        "--sample-rate",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(emu.child.wait().unwrap().success());
    let rec: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(rec["samples_dropped"], 0, "{rec}");
    assert_eq!(rec["link"]["frames_lost"], 0, "{rec}");
    let cmp: Value = serde_json::from_str(&std::fs::read_to_string(out.join("compare/compare.json")).unwrap()).unwrap();
    let offset = cmp["offset"]["offset_ms"].as_f64().unwrap();
    assert!(offset.abs() < 0.5, "{offset} ms: no filter, no delay");
    let channels = cmp["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 5);
    for ch in channels {
        let rms = ch["at_offset"]["rms"].as_f64().unwrap();
        let n = ch["at_offset"]["samples"].as_u64().unwrap();
        assert!(n > 400, "{n} samples");
        assert!(
            (rms - 2.0).abs() < 0.2,
            "{}: RMS {rms} kPa against 2 kPa of noise",
            ch["column"]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
