//! The output files of a comparison as text: `compare.json` (everything) and `compare.csv`
//! (one row per channel). Writing them is the front end's job.

use super::{Comparison, ErrorStats};
use serde_json::{Value, json};

/// The convention of the offset, as the outputs state it.
pub const OFFSET_CONVENTION: &str = "measured(t) ≈ simulated(t − offset)";

/// `compare.json`: the two inputs, the offset and its search, one row per channel, the thesis
/// groups and the skipped columns. Keys carry their unit; a channel's `rms`, `mean_error` and
/// `scale` are in its `unit`; a value that does not exist is `null`.
pub fn comparison_json(c: &Comparison) -> Value {
    let series = |s: &super::SeriesInfo| {
        json!({
            "file": s.source_name,
            "rows": s.rows,
            "start_s": s.start_s,
            "end_s": s.end_s,
            "sample_interval_s": s.sample_interval_s,
        })
    };
    let stats = |e: Option<&ErrorStats>| {
        json!({
            "rms": e.map(|e| e.rms),
            "mean_error": e.map(|e| e.mean),
            "samples": e.map(|e| e.samples),
        })
    };
    let channels: Vec<Value> = c
        .channels
        .iter()
        .map(|ch| {
            json!({
                "column": ch.column,
                "unit": ch.unit,
                "at_offset": stats(Some(&ch.at_offset)),
                "at_zero_offset": stats(ch.at_zero.as_ref()),
                "scale": ch.scale,
            })
        })
        .collect();
    let g = &c.groups;
    let pressure: Vec<Value> = g
        .pressure
        .iter()
        .map(|p| json!({"muscle": p.muscle, "column": p.column, "rms_kPa": p.rms_kpa}))
        .collect();
    let angle: Vec<Value> = g
        .angle
        .iter()
        .map(|a| json!({"joint": a.joint, "column": a.column, "rms_rad": a.rms_rad, "rms_deg": a.rms_deg()}))
        .collect();
    let torso = g.torso_location.as_ref().map(
        |t| json!({"x_column": t.x_column, "z_column": t.z_column, "rmse_m": t.rmse_m, "rmse_cm": t.rmse_m * 100.0}),
    );
    let jump = g.jump_height.as_ref().map(|j| {
        json!({
            "column": j.column,
            "definition": "highest value minus the first, over each whole series",
            "measured_m": j.measured_m,
            "simulated_m": j.simulated_m,
            "measured_highest_m": j.measured_highest_m,
            "simulated_highest_m": j.simulated_highest_m,
            "error_m": j.error_m(),
            "error_cm": j.error_m() * 100.0,
        })
    });
    let skipped: Vec<Value> = c
        .skipped
        .iter()
        .map(|s| json!({"column": s.column, "reason": s.reason.describe()}))
        .collect();
    json!({
        "measured": series(&c.measured),
        "simulated": series(&c.simulated),
        "offset": {
            "convention": OFFSET_CONVENTION,
            "offset_ms": c.fit.offset * 1e3,
            "offset_s": c.fit.offset,
            "max_offset_ms": c.max_offset * 1e3,
            "grid_step_ms": c.fit.step * 1e3,
            "grid_points": c.fit.grid_points,
            "at_search_edge": c.fit.at_edge,
            "normalised_cost": c.fit.cost,
            "normalised_cost_at_zero_offset": c.cost_at_zero,
            "overlap_s": c.fit.overlap,
            "min_overlap_s": c.min_overlap,
            "samples": c.fit.samples,
        },
        "channels": channels,
        "groups": {
            "root_link": c.root,
            "muscle_pressure_rms": pressure,
            "mean_muscle_pressure_rms_kPa": g.mean_pressure_rms_kpa(),
            "joint_angle_rms": angle,
            "mean_joint_angle_rms_deg": g.mean_angle_rms_deg(),
            "torso_location": torso,
            "jump_height": jump,
        },
        "skipped": skipped,
    })
}

/// `compare.csv`: a header, then one row per channel: `column`, `unit`, the RMS and mean error
/// at the best offset and at zero offset (in the column's unit; empty where the series do not
/// overlap without a shift), the samples of each, and the offset in ms.
pub fn comparison_csv(c: &Comparison) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "column",
        "unit",
        "rms",
        "mean_error",
        "samples",
        "rms_zero_offset",
        "mean_error_zero_offset",
        "samples_zero_offset",
        "offset_ms",
    ];
    let mut rows: Vec<Vec<String>> = vec![header.iter().map(|h| h.to_string()).collect()];
    for ch in &c.channels {
        let z = ch.at_zero.as_ref();
        rows.push(vec![
            ch.column.clone(),
            ch.unit.to_string(),
            format!("{}", ch.at_offset.rms),
            format!("{}", ch.at_offset.mean),
            format!("{}", ch.at_offset.samples),
            z.map_or_else(String::new, |e| format!("{}", e.rms)),
            z.map_or_else(String::new, |e| format!("{}", e.mean)),
            z.map_or_else(String::new, |e| format!("{}", e.samples)),
            format!("{}", c.fit.offset * 1e3),
        ]);
    }
    for r in &rows {
        // Writing to a Vec cannot fail; a failed record would only leave the row out.
        let _ = w.write_record(r);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

#[cfg(test)]
mod tests {
    use super::super::{Column, Settings, TimeSeries, compare};
    use super::*;

    #[test]
    fn the_outputs_hold_the_offset_channels_groups_and_skipped_columns() {
        let t: Vec<f64> = (0..200).map(|i| 1e-3 * f64::from(i)).collect();
        let col = |name: &str, f: &dyn Fn(f64) -> f64| Column {
            name: name.into(),
            values: t.iter().map(|&t| f(t)).collect(),
        };
        let sim = TimeSeries::new(
            "sim.csv",
            t.clone(),
            vec![
                col("knee_r_pressure_kPa", &|t| 200.0 * t),
                col("knee_r_angle_rad", &|t| t.sin()),
            ],
        )
        .unwrap();
        let mut log = TimeSeries::new(
            "log.csv",
            t.clone(),
            vec![
                col("knee_r_pressure_kPa", &|t| 200.0 * t + 1.0),
                col("knee_r_angle_rad", &|t| t.sin()),
                col("valve_knee_r", &|_| 1.0),
            ],
        )
        .unwrap();
        log.text_columns.push("note".into());
        let c = compare(&log, &sim, &Settings::default()).unwrap();
        let j = comparison_json(&c);
        assert_eq!(j["measured"]["file"], "log.csv");
        assert_eq!(j["simulated"]["file"], "sim.csv");
        assert_eq!(j["offset"]["convention"], OFFSET_CONVENTION);
        assert_eq!(j["channels"][0]["column"], "knee_r_pressure_kPa");
        assert_eq!(j["channels"][0]["unit"], "kPa");
        assert_eq!(j["groups"]["muscle_pressure_rms"][0]["muscle"], "knee_r");
        assert_eq!(j["groups"]["joint_angle_rms"][0]["joint"], "knee_r");
        assert!(j["groups"]["torso_location"].is_null());
        assert_eq!(j["skipped"][0]["column"], "valve_knee_r");
        assert_eq!(j["skipped"][1]["reason"], "only in the measured file");
        let text = comparison_csv(&c);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("column,unit,rms,mean_error,samples,"));
        assert!(lines[1].starts_with("knee_r_pressure_kPa,kPa,"), "{}", lines[1]);
    }
}
