//! Writing fitted muscle models into the actuation TOML format, so `pamkit simulate` runs a
//! measured muscle: a force surface becomes `force_model = "surface"` with
//! `surface_terms_cm_kPa`, a volume curve becomes `volume_cm3` (thesis Eq. 4.15 units).
//!
//! Only the file's `[muscle]` table is rewritten (its other keys are kept); every other line,
//! comments included, is copied unchanged. The result is checked by loading it.

use super::polynomial::{Polynomial1, Polynomial2};
use crate::description::actuation::{ActuationError, parse_actuation};
use toml::Value;

/// A fitted muscle to write: any of a force surface F(c, p_gauge) and a volume curve V(c).
#[derive(Debug, Clone, Default)]
pub struct MuscleExport<'a> {
    /// Force surface: x = contraction (m), y = gauge pressure (Pa), value in N.
    pub force: Option<&'a Polynomial2>,
    /// Volume curve V(c) in m³, c in m, with the last measured contraction (m).
    pub volume: Option<(&'a Polynomial1, f64)>,
    /// A comment line placed above the table (e.g. the data file and fit metrics).
    pub comment: String,
}

/// Why a fitted model could not be written into an actuation file.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The base file is not valid TOML / actuation, or the result did not load.
    #[error(transparent)]
    Actuation(#[from] ActuationError),
    /// The base file's `[muscle]` table could not be read.
    #[error("{source_name}: {message}")]
    Base {
        /// The base file.
        source_name: String,
        /// What is wrong.
        message: String,
    },
}

/// SI surface coefficients in the file's units: c in cm, p in kPa gauge, F in N.
pub fn surface_terms_cm_kpa(surface: &Polynomial2) -> Vec<(u32, u32, f64)> {
    surface
        .terms
        .iter()
        .map(|&(i, j, a)| (i, j, a / (100f64.powi(i as i32) * 1e-3f64.powi(j as i32))))
        .collect()
}

/// SI volume coefficients (m³ per mᵏ) in cm³ per cmᵏ.
pub fn volume_coefficients_cm(volume: &Polynomial1) -> Vec<f64> {
    volume
        .coefficients
        .iter()
        .enumerate()
        .map(|(k, b)| b / (1e-6 * 100f64.powi(k as i32)))
        .collect()
}

/// The actuation file `base_text` (named `base_name` in errors) with its `[muscle]` table
/// replaced by the fitted models; validated by parsing it as an actuation file.
pub fn actuation_with_muscle(base_text: &str, base_name: &str, muscle: &MuscleExport) -> Result<String, ExportError> {
    let base_err = |message: String| ExportError::Base {
        source_name: base_name.to_string(),
        message,
    };
    parse_actuation(base_text, base_name)?;
    let root: toml::Table = base_text.parse().map_err(|e| base_err(format!("{e}")))?;
    let old = match root.get("muscle") {
        None => toml::Table::new(),
        Some(Value::Table(t)) => t.clone(),
        Some(_) => return Err(base_err("\"muscle\" must be a table".into())),
    };
    let replaced: &[&str] = &[
        if muscle.force.is_some() { "force_model" } else { "" },
        if muscle.force.is_some() {
            "surface_terms_cm_kPa"
        } else {
            ""
        },
        if muscle.volume.is_some() { "volume_cm3" } else { "" },
        if muscle.volume.is_some() { "volume_valid_to" } else { "" },
    ];
    let mut section = String::new();
    for line in muscle.comment.lines() {
        section.push_str(&format!("# {line}\n"));
    }
    section.push_str("[muscle]\n");
    if let Some(f) = muscle.force {
        section.push_str(
            "force_model = \"surface\"              # fitted: F = Σ coef·cⁱ·pʲ (c in cm, p in kPa gauge, F in N)\n",
        );
        section.push_str("surface_terms_cm_kPa = [\n");
        for (i, j, a) in surface_terms_cm_kpa(f) {
            section.push_str(&format!("    [{i}, {j}, {a:e}],\n"));
        }
        section.push_str("]\n");
    }
    if let Some((v, valid_to)) = muscle.volume {
        let coeffs: Vec<String> = volume_coefficients_cm(v).iter().map(|b| format!("{b:e}")).collect();
        section.push_str(&format!(
            "volume_cm3 = [{}]   # fitted: V(c) in cm³, c in cm\n",
            coeffs.join(", ")
        ));
        section.push_str(&format!(
            "volume_valid_to = \"{} cm\"   # last measured contraction\n",
            valid_to * 100.0
        ));
    }
    for (k, v) in &old {
        if !replaced.contains(&k.as_str()) {
            section.push_str(&format!("{} = {}\n", toml_key(k), toml_value(v)));
        }
    }
    let out = replace_table(base_text, "muscle", &section);
    parse_actuation(&out, &format!("{base_name} with the fitted muscle"))?;
    Ok(out)
}

/// `text` with the top-level table `[name]` (header to the next header) replaced by `section`,
/// or with `section` appended when there is none.
fn replace_table(text: &str, name: &str, section: &str) -> String {
    // A table header is a whole line "[name]" or "[[name]]" (an array row "[0, 1, 2.5]," is not).
    let header = |l: &str| {
        let t = l.split('#').next().unwrap_or("").trim();
        t.starts_with('[') && t.ends_with(']') && !t.contains(',')
    };
    let is_ours = |l: &str| {
        let t = l.trim();
        t.strip_prefix('[')
            .and_then(|r| r.split(']').next())
            .is_some_and(|n| n.trim().trim_matches(['"', '\'']) == name && !t.starts_with("[["))
    };
    let lines: Vec<&str> = text.lines().collect();
    let Some(start) = lines.iter().position(|l| is_ours(l)) else {
        return format!("{}\n\n{section}", text.trim_end());
    };
    let end = lines[start + 1..]
        .iter()
        .position(|l| header(l))
        .map_or(lines.len(), |k| start + 1 + k);
    // Keep comment lines that introduce the next table with it.
    let mut cut = end;
    while cut > start + 1 && (lines[cut - 1].trim().starts_with('#') || lines[cut - 1].trim().is_empty()) {
        cut -= 1;
    }
    let mut out = lines[..start].join("\n");
    if !out.is_empty() {
        out.push('\n');
    }
    out.push_str(section);
    if cut < lines.len() {
        out.push('\n');
        out.push_str(&lines[cut..].join("\n"));
    }
    out.push('\n');
    out
}

fn toml_key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        k.to_string()
    } else {
        format!("\"{}\"", k.replace('\\', "\\\\").replace('"', "\\\""))
    }
}

/// A TOML value as source text (the subset actuation files use).
fn toml_value(v: &Value) -> String {
    match v {
        Value::String(s) => format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")),
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => format!("{f:?}"),
        Value::Boolean(b) => b.to_string(),
        Value::Datetime(d) => d.to_string(),
        Value::Array(a) => format!("[{}]", a.iter().map(toml_value).collect::<Vec<_>>().join(", ")),
        Value::Table(t) => format!(
            "{{ {} }}",
            t.iter()
                .map(|(k, v)| format!("{} = {}", toml_key(k), toml_value(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::actuation::JUMPING_ROBOT_ACTUATION;
    use crate::muscle::{ForceModel, MuscleForce};
    use approx::assert_relative_eq;

    #[test]
    fn exported_surface_and_volume_load_and_reproduce_the_fit() {
        let force = Polynomial2 {
            terms: vec![
                (0, 0, -17.39),
                (1, 0, 111.0),
                (0, 1, 2.22e-3),
                (2, 0, -9486.0),
                (1, 1, -0.04481),
                (2, 1, 1.601),
            ],
        };
        let volume = Polynomial1 {
            coefficients: vec![4.243e-5, 3.141e-3, -3.25e-2, 0.13],
        };
        let text = actuation_with_muscle(
            JUMPING_ROBOT_ACTUATION,
            "jumping_robot.toml",
            &MuscleExport {
                force: Some(&force),
                volume: Some((&volume, 0.065)),
                comment: "fitted from test data".into(),
            },
        )
        .unwrap();
        assert!(text.contains("# fitted from test data\n[muscle]"));
        // Everything outside [muscle] survives, comments included.
        assert!(text.contains("[source]                           # the carbon-fibre tank"));
        assert!(text.contains("# Each muscle pulls its joint toward extension"));
        let a = parse_actuation(&text, "out.toml").unwrap();
        for act in &a.actuators {
            let MuscleForce::Surface(s) = &act.muscle.force else {
                panic!("not a surface")
            };
            for (c, p) in [(0.0, 100e3), (0.01, 300e3), (0.03, 550e3)] {
                let fit = force.eval(c, p);
                if fit > 0.0 {
                    assert_relative_eq!(s.eval(p, c).force, fit, max_relative = 1e-12);
                }
            }
            for c in [0.0, 0.02, 0.05, 0.065] {
                assert_relative_eq!(act.muscle.volume.volume(c).0, volume.eval(c), max_relative = 1e-12);
            }
            assert_relative_eq!(
                act.muscle.volume.volume(0.07).0,
                volume.eval(0.065),
                max_relative = 1e-12
            );
            // Keys not replaced are kept: the dead volume is still the tube's.
            assert_relative_eq!(act.muscle.dead_volume, act.tube.volume(), max_relative = 1e-12);
        }
        // Exporting again onto the result (a volume after a force fit) keeps the force fit.
        let volume2 = Polynomial1 {
            coefficients: vec![4.0e-5, 3.0e-3],
        };
        let again = actuation_with_muscle(
            &text,
            "out.toml",
            &MuscleExport {
                volume: Some((&volume2, 0.07)),
                ..Default::default()
            },
        )
        .unwrap();
        let b = parse_actuation(&again, "again.toml").unwrap();
        assert_eq!(b.actuators[0].muscle.force, a.actuators[0].muscle.force);
        assert_relative_eq!(
            b.actuators[0].muscle.volume.volume(0.01).0,
            volume2.eval(0.01),
            max_relative = 1e-12
        );
    }

    #[test]
    fn a_file_without_a_muscle_table_gets_one_and_other_keys_are_kept() {
        let base = JUMPING_ROBOT_ACTUATION.replace("[muscle]", "[muscle]\nlength_scale = 1.5");
        let v = Polynomial1 {
            coefficients: vec![4e-5, 3e-3],
        };
        let out = actuation_with_muscle(
            &base,
            "b.toml",
            &MuscleExport {
                volume: Some((&v, 0.07)),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            out.contains("length_scale = 1.5") && out.contains("force_model = \"mesh_smooth\""),
            "{out}"
        );
        assert_eq!(
            replace_table("[a]\nx = 1\n", "muscle", "[muscle]\ny = 2\n"),
            "[a]\nx = 1\n\n[muscle]\ny = 2\n"
        );
    }

    #[test]
    fn a_broken_base_file_is_reported_with_its_name() {
        // Found by the fuzz tests: a quoted table header ["muscle"] is the same table.
        let quoted = JUMPING_ROBOT_ACTUATION.replace("[muscle]", "[\"muscle\"]");
        assert_ne!(quoted, JUMPING_ROBOT_ACTUATION);
        assert!(actuation_with_muscle(&quoted, "q.toml", &MuscleExport::default()).is_ok());
        let e = actuation_with_muscle("[source\n", "bad.toml", &MuscleExport::default()).unwrap_err();
        assert!(e.to_string().contains("bad.toml"), "{e}");
    }
}
