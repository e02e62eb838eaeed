//! Output folders through the real binary: nothing half-written on a full disk, a failed
//! rename, a failed run or Ctrl-C, and no NaN or ∞ in any CSV or JSON output.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run `pamkit` with extra environment variables (the writers' test hooks).
fn pamkit_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pamkit"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run pamkit")
}

/// A fresh empty folder for one test.
fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pamkit-outputs-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (hidden ones included), relative path → contents.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    if dir.exists() {
        walk(dir, dir, &mut m);
    }
    m
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A failure with exit code 2 whose message contains `needle`.
fn assert_fails(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "should fail ({needle}): {err}{out}");
    assert!(err.contains(needle), "error should mention {needle:?}: {err}");
}

#[test]
fn a_full_disk_leaves_no_temporary_files_and_no_partial_outputs() {
    let root = scratch("diskfull");
    // The run that will meet the full disk (another source pressure than the first run, so
    // every output differs from the old one), measured once with room to spare.
    let probe = root.join("probe");
    let r = pamkit_env(
        &["simulate", "--source", "50 psi", "--out", probe.to_str().unwrap()],
        &[],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let total: usize = snapshot(&probe).values().map(Vec::len).sum();
    std::fs::remove_dir_all(&probe).unwrap();
    let out = root.join("sim");
    let o = out.to_str().unwrap();
    let first = pamkit_env(&["simulate", "--out", o], &[]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let before = snapshot(&out);
    assert!(before.len() >= 10, "simulate writes its outputs: {:?}", before.keys());
    // The last limit stops the last file, summary.json (its wall time varies in length).
    for limit in [0, 1, total / 3, total / 2, total - 1000] {
        let l = limit.to_string();
        let env = [("PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES", l.as_str())];
        let r = pamkit_env(&["simulate", "--source", "50 psi", "--out", o], &env);
        assert_fails(&r, "no space left on device");
        assert!(
            snapshot(&out) == before,
            "disk full after {limit} B: the old outputs must stay as they were"
        );
        assert_eq!(
            names(&root),
            ["sim"],
            "disk full after {limit} B: nothing left beside the output"
        );
        // A new folder (two levels deep) is not made at all.
        let fresh = root.join("new/deeper/sim");
        let r = pamkit_env(
            &["simulate", "--source", "50 psi", "--out", fresh.to_str().unwrap()],
            &env,
        );
        assert_fails(&r, "no space left on device");
        assert_eq!(names(&root), ["sim"], "disk full after {limit} B: no folder made");
    }
    // With room for everything, the same run replaces every file.
    let l = (2 * total).to_string();
    let env = [("PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES", l.as_str())];
    let r = pamkit_env(&["simulate", "--source", "50 psi", "--out", o], &env);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let after = snapshot(&out);
    assert_eq!(after.keys().collect::<Vec<_>>(), before.keys().collect::<Vec<_>>());
    assert!(after.iter().all(|(k, v)| before[k] != *v), "every output rewritten");
    assert_eq!(names(&root), ["sim"]);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn a_failed_rename_at_commit_puts_the_old_outputs_back() {
    let root = scratch("rename");
    let out = root.join("sim");
    let o = out.to_str().unwrap();
    let first = pamkit_env(&["simulate", "--out", o], &[]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let before = snapshot(&out);
    // Another source pressure: every file of the second run differs from the first's.
    // simulate writes 10 files: "9" fails the last move.
    for after in ["0", "2", "5", "9"] {
        let env = [("PAMKIT_TEST_FAIL_RENAME_AFTER", after)];
        let r = pamkit_env(&["simulate", "--source", "50 psi", "--out", o], &env);
        assert_fails(&r, "left as it was");
        assert!(
            snapshot(&out) == before,
            "rename {after} failed: the old outputs must be back"
        );
        assert_eq!(
            names(&root),
            ["sim"],
            "rename {after} failed: nothing left beside the output"
        );
    }
    // A new folder: the one rename of the staging folder fails, and so do the file moves.
    let fresh = root.join("fresh");
    let env = [("PAMKIT_TEST_FAIL_RENAME_AFTER", "0")];
    let r = pamkit_env(&["inflate", "--out", fresh.to_str().unwrap()], &env);
    assert_fails(&r, "left as it was");
    assert_eq!(names(&root), ["sim"]);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn failed_runs_leave_no_empty_output_folders() {
    let root = scratch("failed");
    let d = |s: &str| root.join(s).display().to_string();
    let swarm = |extra: &[&str]| {
        let mut args = vec!["design", "cam", "--particles", "4", "--iterations", "1"];
        args.extend(extra);
        pamkit_env(&args, &[])
    };
    let r = swarm(&["--resume", &d("no-such-checkpoint.json"), "--out", &d("a/cam")]);
    assert_fails(&r, "--resume");
    let r = swarm(&["--checkpoint", &root.display().to_string(), "--out", &d("b/cam")]);
    assert_fails(&r, "--checkpoint");
    let r = pamkit_env(
        &["design", "knee-exo", "--pressure", "0 psi", "--out", &d("c/knee")],
        &[],
    );
    assert_fails(&r, "--pressure");
    let r = pamkit_env(&["calib", "fit-force", &d("missing.csv"), "--out", &d("fit")], &[]);
    assert_fails(&r, "missing.csv");
    assert!(names(&root).is_empty(), "left behind: {:?}", names(&root));
    // A checkpoint in a folder that does not exist yet is made when first written.
    let ck = d("later/ck.json");
    let r = swarm(&["--checkpoint", &ck, "--out", &d("ok")]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(names(&root.join("later")), ["ck.json"]);
    assert_eq!(names(&root), ["later", "ok"]);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn non_finite_numbers_are_refused_naming_file_and_column() {
    let root = scratch("nonfinite");
    // Voltages of 1e200 V overflow the cubic fit's sums: the fit itself refuses them (before
    // the writer's own check, which the output module's unit tests cover), naming the data.
    let data = root.join("huge.csv");
    std::fs::write(&data, "x_V,y_mm\n0,0\n1e200,1\n2e200,4\n3e200,9\n4e200,16\n").unwrap();
    let out = root.join("fit");
    let args = ["calib", "fit-curve", data.to_str().unwrap(), "--x", "x", "--y", "y"];
    let r = pamkit_env(&[&args[..], &["--out", out.to_str().unwrap()]].concat(), &[]);
    assert_fails(&r, &format!("fitting {}", data.display()));
    assert_fails(&r, "came out NaN");
    assert_eq!(names(&root), ["huge.csv"], "nothing written");
    // A cam of radius 0 has no pulley to compare: empty cells there, never NaN.
    let cam = root.join("cam");
    let r = pamkit_env(
        &[
            "cam",
            "--r0",
            "0",
            "--slope",
            "2 cm/rad",
            "--out",
            cam.to_str().unwrap(),
        ],
        &[],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(cam.join("cam.csv")).unwrap();
    let row = text.lines().nth(1).unwrap();
    assert!(row.ends_with(",,"), "{row}");
    assert!(!text.to_lowercase().contains("nan") && !text.contains("inf"), "{text}");
    std::fs::remove_dir_all(&root).ok();
}

#[cfg(unix)]
#[test]
fn ctrl_c_removes_the_staging_folder() {
    let root = scratch("ctrlc");
    let out = root.join("stiffness");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(["design", "stiffness", "--points", "60", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let staging = root.join(format!(".stiffness.staging-{}", child.id()));
    let started = std::time::Instant::now();
    while !staging.exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    if !staging.exists() {
        let _ = child.kill();
        let _ = child.wait();
        panic!("no staging folder appeared");
    }
    // Give the handler time to be installed (it is, right after the staging folder).
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    if !killed.is_ok_and(|s| s.success()) {
        let _ = child.kill();
        let _ = child.wait();
        return; // no `kill` here: nothing to test
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(names(&root).is_empty(), "left behind: {:?}", names(&root));
    std::fs::remove_dir_all(&root).ok();
}
