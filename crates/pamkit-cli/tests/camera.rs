//! `pamkit camera`: a synthetic board set rendered and calibrated through the real binary
//! (the acceptance bounds of issue 17: fx and fy within 0.5 %, the principal point within
//! 2 px, reprojection RMS under 0.2 px), and bad input refused with a clear error.

use std::path::{Path, PathBuf};

mod common;
use common::{pamkit_in as pamkit, text};

/// A fresh, empty folder for one test.
fn sandbox(name: &str) -> PathBuf {
    common::sandbox("camera", name)
}

/// `args` must fail with exit 2, no panic, and an error containing every needle.
fn refused(dir: &Path, args: &[&str], needles: &[&str]) {
    let o = pamkit(dir, args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
    assert!(!t.contains("panicked"), "{args:?}: {t}");
    for n in needles {
        assert!(t.contains(n), "{args:?}: expected {n:?} in: {t}");
    }
}

/// A `key = number` of a TOML text.
fn value(toml: &str, key: &str) -> f64 {
    toml.lines()
        .find_map(|l| l.strip_prefix(&format!("{key} = ")))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no {key} in {toml}"))
}

#[test]
fn synthetic_board_set_calibrates_within_the_acceptance_bounds() {
    let d = sandbox("calibrate");
    let o = pamkit(&d, &["camera", "synth-board", "--out", "boards"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = pamkit(
        &d,
        &[
            "camera",
            "calibrate",
            "boards",
            "--board",
            "9x6",
            "--square",
            "25mm",
            "--out",
            "cal",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("15 of 15 images show the 9x6 board"), "{t}");
    let truth = std::fs::read_to_string(d.join("boards/true_camera.toml")).unwrap();
    let cal = std::fs::read_to_string(d.join("cal/camera.toml")).unwrap();
    for key in ["fx_px", "fy_px"] {
        let e = (value(&cal, key) / value(&truth, key) - 1.0).abs();
        assert!(e < 0.005, "{key}: {e}");
    }
    let pp = (value(&cal, "cx_px") - value(&truth, "cx_px")).hypot(value(&cal, "cy_px") - value(&truth, "cy_px"));
    assert!(pp < 2.0, "principal point off by {pp} px");
    assert!(value(&cal, "rms_px") < 0.2, "{cal}");
    let csv = std::fs::read_to_string(d.join("cal/reprojection.csv")).unwrap();
    assert_eq!(csv.lines().count(), 16);
    assert!(
        std::fs::read_to_string(d.join("cal/camera_opencv.yml"))
            .unwrap()
            .starts_with("%YAML:1.0")
    );
}

#[test]
fn bad_input_is_refused_clearly() {
    let d = sandbox("bad");
    refused(
        &d,
        &["camera", "calibrate", ".", "--board", "9by6"],
        &["--board", "\"9by6\"", "COLSxROWS"],
    );
    refused(
        &d,
        &["camera", "calibrate", ".", "--board", "1x6"],
        &["--board", "COLSxROWS"],
    );
    refused(&d, &["camera", "calibrate", ".", "--square", "25 kg"], &["--square"]);
    refused(
        &d,
        &["camera", "calibrate", "missing"],
        &["IMAGES: missing is not a folder"],
    );
    refused(
        &d,
        &["camera", "calibrate", "."],
        &["holds no .png, .jpg or .jpeg images"],
    );
    // An unreadable image and a board searched for as the wrong size.
    std::fs::create_dir_all(d.join("imgs")).unwrap();
    std::fs::write(d.join("imgs/broken.png"), b"not a png").unwrap();
    let board_png = {
        // A real board image, searched for as the wrong size.
        let o = pamkit(&d, &["camera", "synth-board", "--out", "s", "--views", "3"]);
        assert!(o.status.success(), "{}", text(&o));
        std::fs::read(d.join("s/view_00.png")).unwrap()
    };
    std::fs::write(d.join("imgs/view.png"), &board_png).unwrap();
    refused(
        &d,
        &["camera", "calibrate", "imgs", "--board", "7x5", "--out", "cal"],
        &[
            "0 of 2 images",
            "broken.png: cannot read image",
            "view.png: board not found",
            "at least 3",
        ],
    );
    assert!(!d.join("cal").exists());
    refused(&d, &["camera", "synth-board", "--views", "1"], &["--views"]);
}
