//! Camera files: the TOML round trip, OpenCV YAML and JSON fixtures written by hand in
//! OpenCV's format, and clear errors for bad files.

use super::*;
use crate::checkerboard::synth::reference_camera;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// The fixtures' values, digit for digit as written in them.
#[allow(clippy::excessive_precision)]
fn expected() -> Camera {
    Camera::from_params(
        640,
        480,
        &[
            6.0012345678901234e+02,
            5.9601234567890121e+02,
            0.0,
            3.2351234567890125e+02,
            2.3679876543210988e+02,
            -2.2012345678901234e-01,
            7.0123456789012345e-02,
            8.0123456789012343e-04,
            -5.0123456789012345e-04,
        ],
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pamkit-vision-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn opencv_yaml_and_json_fixtures_read_exactly() {
    assert_eq!(read_camera(&fixture("opencv_camera.yml")).unwrap(), expected());
    assert_eq!(read_camera(&fixture("opencv_camera.json")).unwrap(), expected());
}

#[test]
fn opencv_yaml_round_trips_and_toml_round_trips() {
    let cam = expected();
    assert_eq!(parse_opencv_yaml(&to_opencv_yaml(&cam)).unwrap(), cam);
    let info = CalibrationInfo {
        rms_px: 0.05,
        images: 15,
        board: "9x6".into(),
        square_m: 0.025,
    };
    let p = tmp("camera.toml");
    write_camera_toml(&p, &CameraFile::new(&cam, Some(info))).unwrap();
    assert_eq!(read_camera(&p).unwrap(), cam);
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(
        text.contains("fx_px = 600.123456789012") && text.contains("[distortion]"),
        "{text}"
    );
    let yml = tmp("camera.yml");
    std::fs::write(&yml, to_opencv_yaml(&reference_camera())).unwrap();
    assert_eq!(read_camera(&yml).unwrap(), reference_camera());
}

#[test]
fn bad_files_name_the_file_key_value_and_expectation() {
    let good = std::fs::read_to_string(fixture("opencv_camera.yml")).unwrap();
    let cases = [
        (good.replace("%YAML:1.0", "# no header"), "expected the OpenCV header"),
        (
            good.replace("rows: 3", "rows: three"),
            "camera_matrix: rows = \"three\": expected a positive integer",
        ),
        (
            good.replace("-5.0123456789012345e-04, 0.", "-5.0123456789012345e-04, 0.01"),
            "k3 = 0.01: expected 0",
        ),
        (good.replace("image_width: 640", ""), "missing image_width"),
        (
            good.replace("6.0012345678901234e+02", "-6.0e+02"),
            "fx_px = -600: expected a positive focal length",
        ),
        (
            good.replace("0., 0., 1. ]", "0., 0., 2. ]"),
            "camera_matrix[2][2] = 2: expected 1",
        ),
        (
            good.replace("2.3679876543210988e+02,", "abc,"),
            "data value \"abc\": expected a finite number",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let p = tmp(&format!("bad{k}.yml"));
        std::fs::write(&p, text).unwrap();
        let e = read_camera(&p).unwrap_err().to_string();
        assert!(
            e.contains(&p.display().to_string()) && e.contains(want),
            "case {k}: {e}"
        );
    }
    let p = tmp("bad.json");
    std::fs::write(&p, "{\"image_width\": 640}").unwrap();
    let e = read_camera(&p).unwrap_err().to_string();
    assert!(e.contains("missing image_height"), "{e}");
    let p = tmp("bad.toml");
    std::fs::write(&p, "[image]\nwidth_px = 640\n").unwrap();
    assert!(read_camera(&p).is_err());
    let e = read_camera(Path::new("/nonexistent/cam.toml")).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/cam.toml: cannot read"), "{e}");
}
