//! The controller's pressure filter as a measurement model: what `pamkit identify` passes the
//! simulated pressures through when a run's log was filtered.

use pamkit::identify::PressureFilter;
use pamkit_firmware::{FIR_CUTOFF_HZ, lowpass_taps};

/// The thesis' low-pass FIR (§3.1.2: 20 taps, 10 Hz) at `sample_hz`, as the controller runs it.
pub fn controller_filter(sample_hz: f64) -> PressureFilter {
    PressureFilter {
        taps: lowpass_taps(FIR_CUTOFF_HZ, sample_hz as f32)
            .iter()
            .map(|&t| f64::from(t))
            .collect(),
        period_s: 1.0 / sample_hz,
    }
}

/// The filter a run's `run.json` (text `json`, named `source` in errors) says its pressures
/// went through: `None` for an unfiltered run.
pub fn logged_filter(json: &str, source: &str) -> Result<Option<PressureFilter>, String> {
    let run: serde_json::Value = serde_json::from_str(json).map_err(|e| format!("{source}: not valid JSON: {e}"))?;
    match run.get("filtered") {
        Some(serde_json::Value::Bool(false)) | None => Ok(None),
        Some(serde_json::Value::Bool(true)) => {
            let hz = run
                .get("sample_rate_Hz")
                .and_then(serde_json::Value::as_f64)
                .filter(|&h| h > 0.0 && h.is_finite())
                .ok_or_else(|| {
                    format!("{source}: filtered, but sample_rate_Hz is missing or not a positive number (Hz)")
                })?;
            Ok(Some(controller_filter(hz)))
        }
        Some(v) => Err(format!("{source}: filtered = {v}: expected true or false")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_filtered_run_gives_the_controller_s_fir_and_an_unfiltered_one_none() {
        let f = logged_filter(r#"{"filtered": true, "sample_rate_Hz": 100}"#, "run.json")
            .unwrap()
            .unwrap();
        assert_eq!(f.taps.len(), 20);
        assert!((f.taps.iter().sum::<f64>() - 1.0).abs() < 1e-6, "unit gain at DC");
        assert!((f.period_s - 0.01).abs() < 1e-15);
        assert_eq!(logged_filter(r#"{"filtered": false}"#, "run.json").unwrap(), None);
        let e = logged_filter(r#"{"filtered": true}"#, "run.json").unwrap_err();
        assert!(e.contains("run.json") && e.contains("sample_rate_Hz"), "{e}");
        assert!(logged_filter("{", "run.json").unwrap_err().contains("not valid JSON"));
    }
}
