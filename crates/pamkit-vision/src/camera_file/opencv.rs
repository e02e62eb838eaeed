//! OpenCV calibration files as `cv::FileStorage` writes them: the subset of YAML (`%YAML:1.0`,
//! top-level `key: value` and `key: !!opencv-matrix` blocks with `rows`, `cols`, `dt`,
//! `data: [...]`) and the equivalent JSON (`{"type_id": "opencv-matrix", ...}`).
//!
//! Keys read: `camera_matrix` (3 × 3), `distortion_coefficients` (1 × N or N × 1, N of 4, 5,
//! 8, 12 or 14, of which pamkit's model uses k1 k2 p1 p2: the rest must be 0), and
//! `image_width`, `image_height`.

use crate::camera::{Camera, Distortion, Intrinsics};
use std::collections::HashMap;

/// A top-level value of the file.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    /// A scalar, as written.
    Scalar(String),
    /// An `opencv-matrix`.
    Matrix { rows: usize, cols: usize, data: Vec<f64> },
    /// Anything else (nested maps, sequences), not used.
    Other,
}

/// Parse an OpenCV `cv::FileStorage` YAML calibration file. OpenCV persistence (YAML 1.0 subset).
pub fn parse_opencv_yaml(text: &str) -> Result<Camera, String> {
    let mut lines = text.lines().enumerate().peekable();
    let first = lines
        .by_ref()
        .find(|(_, l)| !l.trim().is_empty())
        .map(|(_, l)| l.trim())
        .unwrap_or("");
    if !first.starts_with("%YAML") {
        return Err(format!(
            "first line {first:?}: expected the OpenCV header \"%YAML:1.0\""
        ));
    }
    let mut map: HashMap<String, Value> = HashMap::new();
    while let Some((n, raw)) = lines.next() {
        let line = strip_comment(raw);
        if line.trim().is_empty() || line.trim() == "---" || line.trim() == "..." {
            continue;
        }
        if line.starts_with([' ', '\t']) {
            // Indented lines belong to a block we skip.
            continue;
        }
        let Some((key, rest)) = line.split_once(':') else {
            return Err(format!("line {}: {:?}: expected \"key: value\"", n + 1, line.trim()));
        };
        let key = key.trim().to_string();
        let rest = rest.trim();
        if rest.starts_with("!!opencv-matrix") {
            // Gather the indented block.
            let mut block = String::new();
            while let Some((_, l)) = lines.peek() {
                let l = strip_comment(l);
                if !l.trim().is_empty() && !l.starts_with([' ', '\t']) {
                    break;
                }
                block.push_str(l.trim());
                block.push('\n');
                lines.next();
            }
            map.insert(key.clone(), yaml_matrix(&key, &block, n + 1)?);
        } else if rest.is_empty() {
            map.insert(key, Value::Other);
        } else {
            map.insert(key, Value::Scalar(rest.trim_matches('"').to_string()));
        }
    }
    camera_from(&map)
}

/// The part of a line before a `#` comment (OpenCV writes none inside values it reads here).
fn strip_comment(l: &str) -> &str {
    l.split_once('#').map_or(l, |(a, _)| a)
}

/// An `opencv-matrix` block: `rows`, `cols`, `dt`, `data: [ ... ]` (data may span lines).
fn yaml_matrix(key: &str, block: &str, line: usize) -> Result<Value, String> {
    let mut fields: HashMap<&str, &str> = HashMap::new();
    let mut data = None;
    if let Some(start) = block.find("data:") {
        let after = &block[start + 5..];
        let (Some(open), Some(close)) = (after.find('['), after.find(']')) else {
            return Err(format!("{key} (line {line}): data: expected a list \"[ ... ]\""));
        };
        let list = after.get(open + 1..close).unwrap_or("");
        data = Some(parse_list(key, list)?);
        for l in block[..start].lines() {
            if let Some((k, v)) = l.split_once(':') {
                fields.insert(k.trim(), v.trim());
            }
        }
    }
    let data = data.ok_or_else(|| format!("{key} (line {line}): missing data: expected \"data: [ ... ]\""))?;
    let dim = |f: &str| -> Result<usize, String> {
        let v = fields
            .get(f)
            .ok_or_else(|| format!("{key}: missing {f}: expected a positive integer"))?;
        v.parse::<usize>()
            .map_err(|_| format!("{key}: {f} = {v:?}: expected a positive integer"))
    };
    let (rows, cols) = (dim("rows")?, dim("cols")?);
    let dt = fields.get("dt").copied().unwrap_or("d");
    if !matches!(dt, "d" | "f") {
        return Err(format!("{key}: dt = {dt:?}: expected \"d\" (double) or \"f\" (float)"));
    }
    Ok(Value::Matrix { rows, cols, data })
}

fn parse_list(key: &str, list: &str) -> Result<Vec<f64>, String> {
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            let v = s.parse::<f64>().ok().filter(|v| v.is_finite());
            v.ok_or_else(|| format!("{key}: data value {s:?}: expected a finite number"))
        })
        .collect()
}

/// Parse an OpenCV `cv::FileStorage` JSON calibration file. OpenCV persistence (JSON).
pub fn parse_opencv_json(text: &str) -> Result<Camera, String> {
    let root: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let obj = root.as_object().ok_or("expected a JSON object at the top level")?;
    let mut map = HashMap::new();
    for (k, v) in obj {
        let val = match v {
            serde_json::Value::Object(m) if m.get("type_id").and_then(|t| t.as_str()) == Some("opencv-matrix") => {
                let dim = |f: &str| -> Result<usize, String> {
                    let x = m
                        .get(f)
                        .ok_or_else(|| format!("{k}: missing {f}: expected a positive integer"))?;
                    x.as_u64()
                        .map(|u| u as usize)
                        .ok_or_else(|| format!("{k}: {f} = {x}: expected a positive integer"))
                };
                let dt = m.get("dt").and_then(|d| d.as_str()).unwrap_or("d");
                if !matches!(dt, "d" | "f") {
                    return Err(format!("{k}: dt = {dt:?}: expected \"d\" (double) or \"f\" (float)"));
                }
                let data = m
                    .get("data")
                    .and_then(|d| d.as_array())
                    .ok_or_else(|| format!("{k}: missing data: expected a list of numbers"))?
                    .iter()
                    .map(|x| {
                        x.as_f64()
                            .ok_or_else(|| format!("{k}: data value {x}: expected a number"))
                    })
                    .collect::<Result<Vec<f64>, String>>()?;
                Value::Matrix {
                    rows: dim("rows")?,
                    cols: dim("cols")?,
                    data,
                }
            }
            serde_json::Value::Number(n) => Value::Scalar(n.to_string()),
            serde_json::Value::String(s) => Value::Scalar(s.clone()),
            _ => Value::Other,
        };
        map.insert(k.clone(), val);
    }
    camera_from(&map)
}

/// The camera from the parsed keys, checking shapes and values.
fn camera_from(map: &HashMap<String, Value>) -> Result<Camera, String> {
    let size = |key: &str| -> Result<u32, String> {
        match map.get(key) {
            Some(Value::Scalar(s)) => s
                .parse::<u32>()
                .ok()
                .filter(|&v| v > 0)
                .ok_or_else(|| format!("{key} = {s:?}: expected a positive integer (px)")),
            Some(_) => Err(format!("{key}: expected a positive integer (px)")),
            None => Err(format!("missing {key}: expected the image size in px")),
        }
    };
    let matrix = |key: &str| -> Result<(usize, usize, &Vec<f64>), String> {
        match map.get(key) {
            Some(Value::Matrix { rows, cols, data }) => {
                if data.len() != rows * cols {
                    return Err(format!(
                        "{key}: {} data values for {rows}x{cols}: expected {}",
                        data.len(),
                        rows * cols
                    ));
                }
                Ok((*rows, *cols, data))
            }
            Some(_) => Err(format!("{key}: expected an !!opencv-matrix")),
            None => Err(format!("missing {key}: expected an !!opencv-matrix")),
        }
    };
    let (width_px, height_px) = (size("image_width")?, size("image_height")?);
    let (r, c, k) = matrix("camera_matrix")?;
    if (r, c) != (3, 3) {
        return Err(format!("camera_matrix: {r}x{c}: expected 3x3"));
    }
    for (idx, want, name) in [
        (3, 0.0, "[1][0]"),
        (6, 0.0, "[2][0]"),
        (7, 0.0, "[2][1]"),
        (8, 1.0, "[2][2]"),
    ] {
        let v = k.get(idx).copied().unwrap_or(f64::NAN);
        if (v - want).abs() > 1e-9 {
            return Err(format!(
                "camera_matrix{name} = {v}: expected {want} (an upper-triangular camera matrix)"
            ));
        }
    }
    let (r, c, d) = matrix("distortion_coefficients")?;
    let n = r * c;
    if (r != 1 && c != 1) || ![4, 5, 8, 12, 14].contains(&n) {
        return Err(format!(
            "distortion_coefficients: {r}x{c}: expected 1xN or Nx1 with N of 4, 5, 8, 12 or 14"
        ));
    }
    const NAMES: [&str; 14] = [
        "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tx", "ty",
    ];
    for (name, v) in NAMES.iter().zip(d).skip(4) {
        if *v != 0.0 {
            return Err(format!(
                "distortion_coefficients: {name} = {v}: expected 0 (pamkit's model has k1, k2, p1, p2 only; calibrate with cv::CALIB_FIX_K3, or with `pamkit camera calibrate`)"
            ));
        }
    }
    let cam = Camera {
        width_px,
        height_px,
        intrinsics: Intrinsics {
            fx_px: k[0],
            fy_px: k[4],
            skew_px: k[1],
            cx_px: k[2],
            cy_px: k[5],
        },
        distortion: Distortion {
            k1: d[0],
            k2: d[1],
            p1: d[2],
            p2: d[3],
        },
    };
    super::validate(&cam)?;
    Ok(cam)
}

/// A camera as OpenCV's calibration sample writes it with `cv::FileStorage` (YAML), so
/// OpenCV programs can read pamkit's calibrations. OpenCV persistence (YAML 1.0 subset).
pub fn to_opencv_yaml(cam: &Camera) -> String {
    let i = &cam.intrinsics;
    let d = &cam.distortion;
    let e = |v: f64| format!("{v:.17e}");
    format!(
        "%YAML:1.0\n---\nimage_width: {}\nimage_height: {}\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ {}, {}, {}, 0., {}, {},\n       0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ {}, {}, {}, {}, 0. ]\n",
        cam.width_px,
        cam.height_px,
        e(i.fx_px),
        e(i.skew_px),
        e(i.cx_px),
        e(i.fy_px),
        e(i.cy_px),
        e(d.k1),
        e(d.k2),
        e(d.p1),
        e(d.p2)
    )
}
