//! `markers.toml`: the markers to track, each with its link and its HSV window in OpenCV
//! units, read with errors that name the file, the key, the value and what was expected.
//!
//! ```toml
//! [[marker]]
//! name = "torso_a"     # column prefix in tracks.csv
//! link = "torso"       # the robot link it is fixed to
//! h = [170, 10]        # hue from, to (0–180; from > to wraps through 180, for red)
//! s = [100, 255]       # saturation from, to (0–255)
//! v = [80, 255]        # value from, to (0–255)
//! min_area_px = 12     # optional: smallest blob (px, default 5)
//! max_area_px = 5000   # optional: largest blob (px, default no limit)
//! point_m = [0.1, 0, 0] # optional: the marker's centre in the link's frame (m), which
//!                       # `pamkit video kinematics` needs
//! ```

use super::hsv::HsvWindow;
use std::path::Path;

/// Default smallest blob area (px): fewer pixels are taken for noise.
pub const DEFAULT_MIN_AREA_PX: usize = 5;

/// One marker to track.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSpec {
    /// Its name (a CSV column prefix: letters, digits, `_` and `-`).
    pub name: String,
    /// The robot link it is fixed to.
    pub link: String,
    /// Its colour window.
    pub window: HsvWindow,
    /// Smallest blob area (px).
    pub min_area_px: usize,
    /// Largest blob area (px).
    pub max_area_px: usize,
    /// The marker's centre in its link's frame (m), when given.
    pub point_m: Option<[f64; 3]>,
}

/// A `markers.toml` that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct MarkersFileError {
    /// The file, as given.
    pub file: String,
    /// What is wrong: the key, the value and what was expected.
    pub message: String,
}

/// Read a `markers.toml` file.
pub fn read_markers(path: &Path) -> Result<Vec<MarkerSpec>, MarkersFileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| MarkersFileError {
        file: file.clone(),
        message: format!("cannot read: {e}"),
    })?;
    parse_markers(&text).map_err(|message| MarkersFileError { file, message })
}

/// Parse the text of a `markers.toml`; the error names the key, the value and what was expected.
pub fn parse_markers(text: &str) -> Result<Vec<MarkerSpec>, String> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("not valid TOML: {e}"))?;
    for key in table.keys() {
        if key != "marker" {
            return Err(format!("unknown key `{key}`: expected only [[marker]] tables"));
        }
    }
    let Some(list) = table.get("marker") else {
        return Err("no [[marker]] table: expected at least one marker".into());
    };
    let Some(list) = list.as_array() else {
        return Err(format!("`marker` = {list}: expected [[marker]] tables"));
    };
    if list.is_empty() {
        return Err("no [[marker]] table: expected at least one marker".into());
    }
    let mut out: Vec<MarkerSpec> = Vec::with_capacity(list.len());
    for (k, item) in list.iter().enumerate() {
        let at = format!("marker[{k}]");
        let Some(t) = item.as_table() else {
            return Err(format!("{at} = {item}: expected a [[marker]] table"));
        };
        for key in t.keys() {
            if !matches!(
                key.as_str(),
                "name" | "link" | "h" | "s" | "v" | "min_area_px" | "max_area_px" | "point_m"
            ) {
                return Err(format!(
                    "{at}.{key}: unknown key: expected name, link, h, s, v, min_area_px, max_area_px or point_m"
                ));
            }
        }
        let name = string(t, &at, "name", "the marker's name (letters, digits, _ or -)")?;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(format!(
                "{at}.name = {name:?}: expected letters, digits, _ or - (it names CSV columns)"
            ));
        }
        if out.iter().any(|m| m.name == name) {
            return Err(format!(
                "{at}.name = {name:?}: expected a name not used by an earlier marker"
            ));
        }
        let link = string(t, &at, "link", "the name of the robot link the marker is on")?;
        let h = range(t, &at, "h", 180.0, "hue")?;
        let s = range(t, &at, "s", 255.0, "saturation")?;
        let v = range(t, &at, "v", 255.0, "value")?;
        if s[0] > s[1] {
            return Err(format!(
                "{at}.s = [{}, {}]: expected from ≤ to (only hue wraps)",
                s[0], s[1]
            ));
        }
        if v[0] > v[1] {
            return Err(format!(
                "{at}.v = [{}, {}]: expected from ≤ to (only hue wraps)",
                v[0], v[1]
            ));
        }
        let min_area_px = area(t, &at, "min_area_px")?.unwrap_or(DEFAULT_MIN_AREA_PX);
        let max_area_px = area(t, &at, "max_area_px")?.unwrap_or(usize::MAX);
        if min_area_px > max_area_px {
            return Err(format!(
                "{at}.max_area_px = {max_area_px}: expected at least min_area_px ({min_area_px})"
            ));
        }
        let point_m = point(t, &at)?;
        out.push(MarkerSpec {
            name,
            link,
            window: HsvWindow { h, s, v },
            min_area_px,
            max_area_px,
            point_m,
        });
    }
    Ok(out)
}

fn string(t: &toml::Table, at: &str, key: &str, expected: &str) -> Result<String, String> {
    match t.get(key) {
        None => Err(format!("{at}: missing key `{key}`: expected {expected}")),
        Some(toml::Value::String(s)) => Ok(s.clone()),
        Some(v) => Err(format!("{at}.{key} = {v}: expected a string, {expected}")),
    }
}

/// `[from, to]`, each a number in 0 to `max`.
fn range(t: &toml::Table, at: &str, key: &str, max: f64, what: &str) -> Result<[f64; 2], String> {
    let expected = format!("[from, to], {what} in 0 to {max} (OpenCV units)");
    let Some(v) = t.get(key) else {
        return Err(format!("{at}: missing key `{key}`: expected {expected}"));
    };
    let nums: Option<Vec<f64>> = v.as_array().map(|a| {
        a.iter()
            .filter_map(|x| x.as_integer().map(|i| i as f64).or_else(|| x.as_float()))
            .collect()
    });
    match nums {
        Some(n) if n.len() == 2 && v.as_array().is_some_and(|a| a.len() == 2) => {
            if n.iter().all(|x| x.is_finite() && (0.0..=max).contains(x)) {
                Ok([n[0], n[1]])
            } else {
                Err(format!("{at}.{key} = {v}: expected {expected}"))
            }
        }
        _ => Err(format!("{at}.{key} = {v}: expected {expected}")),
    }
}

/// `point_m = [x, y, z]`, finite metres within 10 m of the link origin.
fn point(t: &toml::Table, at: &str) -> Result<Option<[f64; 3]>, String> {
    let Some(v) = t.get("point_m") else {
        return Ok(None);
    };
    let bad = || {
        format!(
            "{at}.point_m = {v}: expected [x, y, z], the marker's centre in its link's frame in m (each within ±10 m)"
        )
    };
    let a = v.as_array().ok_or_else(bad)?;
    if a.len() != 3 {
        return Err(bad());
    }
    let mut p = [0.0; 3];
    for (i, x) in a.iter().enumerate() {
        let x = x
            .as_float()
            .or_else(|| x.as_integer().map(|i| i as f64))
            .ok_or_else(bad)?;
        if !(x.is_finite() && x.abs() <= 10.0) {
            return Err(bad());
        }
        p[i] = x;
    }
    Ok(Some(p))
}

fn area(t: &toml::Table, at: &str, key: &str) -> Result<Option<usize>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(toml::Value::Integer(i)) if *i >= 1 => Ok(Some(*i as usize)),
        Some(v) => Err(format!(
            "{at}.{key} = {v}: expected a whole number of pixels, at least 1"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[[marker]]
name = "torso_a"
link = "torso"
h = [170, 10]
s = [100, 255]
v = [80, 255]

[[marker]]
name = "shank_r"
link = "shank_r"
h = [50, 70]
s = [100, 255]
v = [60, 255]
min_area_px = 12
max_area_px = 4000
point_m = [0, 0.05, -0.3]
"#;

    #[test]
    fn reads_markers() {
        let m = parse_markers(GOOD).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].window.h, [170.0, 10.0]);
        assert_eq!(m[0].min_area_px, DEFAULT_MIN_AREA_PX);
        assert_eq!(m[1].max_area_px, 4000);
        assert_eq!(m[1].link, "shank_r");
        assert_eq!((m[0].point_m, m[1].point_m), (None, Some([0.0, 0.05, -0.3])));
    }

    #[test]
    fn bad_files_name_key_value_and_expectation() {
        let missing = GOOD.replacen("s = [100, 255]\n", "", 1);
        let e = parse_markers(&missing).unwrap_err();
        assert!(
            e.contains("marker[0]") && e.contains("`s`") && e.contains("0 to 255"),
            "{e}"
        );
        let hue = GOOD.replace("h = [50, 70]", "h = [50, 200]");
        let e = parse_markers(&hue).unwrap_err();
        assert!(e.contains("marker[1].h = [50, 200]") && e.contains("0 to 180"), "{e}");
        let e = parse_markers("[[marker]]\nname = 3\n").unwrap_err();
        assert!(
            e.contains("marker[0].name = 3") && e.contains("expected a string"),
            "{e}"
        );
        let e = parse_markers(&GOOD.replace("max_area_px = 4000", "max_area_px = -1")).unwrap_err();
        assert!(e.contains("max_area_px = -1"), "{e}");
        let e = parse_markers(&GOOD.replace("shank_r\"\nlink", "torso_a\"\nlink")).unwrap_err();
        assert!(e.contains("not used by an earlier marker"), "{e}");
        let e = parse_markers(&GOOD.replace("[0, 0.05, -0.3]", "[0, 0.05]")).unwrap_err();
        assert!(e.contains("marker[1].point_m = [0, 0.05]") && e.contains("in m"), "{e}");
        assert!(parse_markers("").unwrap_err().contains("no [[marker]]"));
        assert!(parse_markers("[[marker]\n").unwrap_err().contains("not valid TOML"));
    }

    #[test]
    fn file_errors_name_the_file() {
        let e = read_markers(Path::new("/nonexistent/markers.toml")).unwrap_err();
        assert!(
            e.to_string().starts_with("/nonexistent/markers.toml: cannot read"),
            "{e}"
        );
    }
}
