//! A sensorized muscle's calibration (thesis §3.1.4): contraction and force as polynomial
//! surfaces of its two optical-sensor voltages, and the calibration file that stores them.
//!
//! File format (TOML, written by `pamkit calib fit-sensor`): one `[[muscle]]` per muscle with
//! `name`, and `contraction_m` / `force_N`, each a list of `[i, j, coefficient]` meaning
//! `Σ coefficient · Lⁱ · Pʲ` with L the length-sensor and P the pressure-sensor voltage in V.
//! Optional fit metrics (`*_r_squared`, `*_rmse`) and the data file name are kept for people.

use super::fit::SurfaceFit;
use super::polynomial::{MAX_POWER, Polynomial2};
use toml::Value;

/// One muscle's entry of a calibration file: its models, their fit metrics (contraction, force)
/// and the data file they were fitted to (empty when none).
pub type CalibrationEntry = (MuscleCalibration, Option<[ModelMetrics; 2]>, String);

/// The calibration entry of muscle `name` from its contraction and force surface fits
/// (thesis §3.1.4), with their R² and RMSE.
pub fn calibration_entry(name: &str, contraction: SurfaceFit, force: SurfaceFit, data: String) -> CalibrationEntry {
    let metrics = [&contraction.quality, &force.quality].map(|q| ModelMetrics {
        r_squared: q.r_squared,
        rmse: q.rmse,
    });
    (
        MuscleCalibration {
            name: name.to_string(),
            contraction: contraction.polynomial,
            force: force.polynomial,
        },
        Some(metrics),
        data,
    )
}

/// One muscle's sensor models.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleCalibration {
    /// The muscle's name; arm logs carry its voltages as `<name>_length_V`, `<name>_pressure_V`.
    pub name: String,
    /// Contraction (m) from (length-sensor V, pressure-sensor V).
    pub contraction: Polynomial2,
    /// Force (N) from (length-sensor V, pressure-sensor V).
    pub force: Polynomial2,
}

impl MuscleCalibration {
    /// Thesis Figs. 3.7–3.8: contraction (m) and force (N) from the two sensor voltages.
    #[inline]
    pub fn estimate(&self, length_v: f64, pressure_v: f64) -> (f64, f64) {
        (
            self.contraction.eval(length_v, pressure_v),
            self.force.eval(length_v, pressure_v),
        )
    }
}

/// Fit metrics written beside a model (for people; not read back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelMetrics {
    /// R².
    pub r_squared: f64,
    /// RMSE, SI.
    pub rmse: f64,
}

/// A calibration file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {key}: {message}")]
pub struct CalibrationError {
    /// The file.
    pub source_name: String,
    /// The key, e.g. `muscle[2].force_N[3]`.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// Write calibrations (with optional metrics and data-file names) as a calibration file.
pub fn write_calibration(muscles: &[CalibrationEntry]) -> String {
    let mut s = String::from(
        "# pamkit sensorized-muscle calibration (thesis §3.1.4), written by `pamkit calib fit-sensor`.\n\
         # Each model is Σ coefficient·Lⁱ·Pʲ over [i, j, coefficient] terms, with L the length-sensor\n\
         # and P the pressure-sensor voltage in V; contraction_m gives metres, force_N newtons.\n",
    );
    for (m, metrics, data) in muscles {
        s.push_str(&format!("\n[[muscle]]\nname = \"{}\"\n", m.name.replace('"', "'")));
        if !data.is_empty() {
            s.push_str(&format!("data = \"{}\"\n", data.replace('\\', "/").replace('"', "'")));
        }
        for (key, p, k) in [("contraction_m", &m.contraction, 0), ("force_N", &m.force, 1)] {
            s.push_str(&format!("{key} = [\n"));
            for &(i, j, a) in &p.terms {
                s.push_str(&format!("    [{i}, {j}, {a:e}],\n"));
            }
            s.push_str("]\n");
            if let Some(mm) = metrics {
                let (unit, scale) = if k == 0 { ("mm", 1e3) } else { ("N", 1.0) };
                let stem = key.split('_').next().unwrap_or(key);
                s.push_str(&format!(
                    "{stem}_r_squared = {:.6}\n{stem}_rmse = \"{:.4} {unit}\"\n",
                    mm[k].r_squared,
                    mm[k].rmse * scale
                ));
            }
        }
    }
    s
}

/// Read a calibration file; `source_name` names it in errors.
pub fn parse_calibration(text: &str, source_name: &str) -> Result<Vec<MuscleCalibration>, CalibrationError> {
    let err = |key: &str, message: String| CalibrationError {
        source_name: source_name.to_string(),
        key: key.to_string(),
        message,
    };
    let root: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| err("(file)", e.message().to_string()))?;
    if let Some(k) = root.keys().find(|k| k.as_str() != "muscle") {
        return Err(err(
            k,
            format!(
                "{} (a calibration file holds only [[muscle]] entries)",
                crate::keys::unknown_key(k, &["muscle"])
            ),
        ));
    }
    let list = root
        .get("muscle")
        .and_then(Value::as_array)
        .filter(|a| !a.is_empty())
        .ok_or_else(|| err("muscle", "missing: expected one or more [[muscle]] entries".into()))?;
    let mut out: Vec<MuscleCalibration> = Vec::new();
    for (n, m) in list.iter().enumerate() {
        let path = format!("muscle[{}]", n + 1);
        let t = m.as_table().ok_or_else(|| err(&path, "expected a table".into()))?;
        const KNOWN: [&str; 8] = [
            "name",
            "data",
            "contraction_m",
            "force_N",
            "contraction_r_squared",
            "contraction_rmse",
            "force_r_squared",
            "force_rmse",
        ];
        if let Some(k) = t.keys().find(|k| !KNOWN.contains(&k.as_str())) {
            return Err(err(&format!("{path}.{k}"), crate::keys::unknown_key(k, &KNOWN)));
        }
        let name = t
            .get("name")
            .and_then(Value::as_str)
            .filter(|s| !s.trim().is_empty())
            .ok_or_else(|| {
                err(
                    &format!("{path}.name"),
                    "missing: expected the muscle's name, e.g. \"m1\"".into(),
                )
            })?;
        if out.iter().any(|c| c.name == name) {
            return Err(err(&format!("{path}.name"), format!("\"{name}\" is calibrated twice")));
        }
        let terms = |key: &str| -> Result<Polynomial2, CalibrationError> {
            let k = format!("{path}.{key}");
            let a = t.get(key).and_then(Value::as_array).ok_or_else(|| {
                err(
                    &k,
                    "missing: expected [[i, j, coefficient], ...] in powers of the length and pressure sensor voltages"
                        .into(),
                )
            })?;
            let mut terms = Vec::with_capacity(a.len());
            for (q, term) in a.iter().enumerate() {
                let parsed = term.as_array().filter(|v| v.len() == 3).and_then(|v| {
                    let i = v[0].as_integer().filter(|&x| (0..=MAX_POWER as i64).contains(&x))?;
                    let j = v[1].as_integer().filter(|&x| (0..=MAX_POWER as i64).contains(&x))?;
                    let c = v[2]
                        .as_float()
                        .or_else(|| v[2].as_integer().map(|x| x as f64))
                        .filter(|c| c.is_finite())?;
                    Some((i as u32, j as u32, c))
                });
                terms.push(parsed.ok_or_else(|| {
                    err(
                        &format!("{k}[{}]", q + 1),
                        format!("expected [i, j, coefficient] with powers 0–{MAX_POWER}"),
                    )
                })?);
            }
            if terms.is_empty() {
                return Err(err(&k, "no terms".into()));
            }
            Ok(Polynomial2 { terms })
        };
        out.push(MuscleCalibration {
            name: name.to_string(),
            contraction: terms("contraction_m")?,
            force: terms("force_N")?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> MuscleCalibration {
        MuscleCalibration {
            name: "m1".into(),
            contraction: Polynomial2 {
                terms: vec![(0, 0, 1.25e-3), (1, 0, 0.0123456789012345), (1, 1, -3.3e-4)],
            },
            force: Polynomial2 {
                terms: vec![(0, 0, 100.0), (0, 1, -25.5), (2, 1, 0.1)],
            },
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let m = sample();
        let metrics = [
            ModelMetrics {
                r_squared: 0.997,
                rmse: 4.9e-4,
            },
            ModelMetrics {
                r_squared: 0.99,
                rmse: 2.8,
            },
        ];
        let text = write_calibration(&[(m.clone(), Some(metrics), "muscle1_blocked_force.csv".into())]);
        assert!(text.contains("contraction_rmse = \"0.4900 mm\""), "{text}");
        let back = parse_calibration(&text, "cal.toml").unwrap();
        assert_eq!(back, vec![m]);
    }

    #[test]
    fn errors_name_the_key() {
        let e =
            parse_calibration("[[muscle]]\nname = \"m1\"\ncontraction_m = [[0, 0, 1.0]]\n", "cal.toml").unwrap_err();
        assert_eq!(e.key, "muscle[1].force_N");
        let e = parse_calibration(
            "[[muscle]]\nname = \"m1\"\ncontraction_m = [[0, 0, 1.0]]\nforce_N = [[0, 12, 1.0]]\n",
            "cal.toml",
        )
        .unwrap_err();
        assert_eq!(e.key, "muscle[1].force_N[1]");
        assert!(e.to_string().starts_with("cal.toml: "), "{e}");
        let e = parse_calibration("[[muscle]]\nname = \"m1\"\nforse_N = 1\n", "cal.toml").unwrap_err();
        assert_eq!(e.key, "muscle[1].forse_N");
        assert!(parse_calibration("x = 1", "c.toml").unwrap_err().key == "x");
        // Found by the fuzz tests: an empty list of muscles is refused like a missing one.
        assert_eq!(parse_calibration("muscle = []", "c.toml").unwrap_err().key, "muscle");
        assert!(parse_calibration("[[muscle", "c.toml").is_err());
    }
}
