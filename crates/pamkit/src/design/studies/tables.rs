//! The studies' output tables: one CSV row per evaluated design, a swarm's progress, and the
//! findings as JSON entries of `summary.json`. Units are in the column names.

use super::finding::Finding;
use crate::design::problem::{DesignProblem, Evaluation};
use crate::design::variables::DesignVariable;
use std::fmt::Write as _;

/// The measure columns after the design's own (pressure in kPa gauge).
const MEASURES: [&str; 7] = [
    "lifted_off",
    "jump_height_m",
    "com_rise_m",
    "liftoff_time_s",
    "air_used_kg",
    "peak_pressure_kPa",
    "cost",
];

/// One CSV cell: the number, or empty for NaN, the evaluations' "no value" (no liftoff, or
/// a design that could not be simulated) — a CSV output never holds NaN.
fn cell(x: f64) -> String {
    if x.is_nan() { String::new() } else { format!("{x}") }
}

/// One CSV row per (job, evaluation): the design's variables in SI, then what the jump did
/// (empty cells where a measure has no value).
pub fn evaluation_csv(problem: &DesignProblem, jobs: &[(usize, Vec<f64>)], evals: &[Evaluation]) -> String {
    let mut header: Vec<String> = problem.variables.iter().map(DesignVariable::column).collect();
    header.extend(MEASURES.iter().map(|m| m.to_string()));
    let mut text = header.join(",");
    text.push('\n');
    for ((_, x), e) in jobs.iter().zip(evals) {
        for v in x {
            let _ = write!(text, "{v},");
        }
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{}",
            u8::from(e.lifted_off),
            cell(e.jump_height),
            cell(e.com_rise),
            cell(e.liftoff_time),
            cell(e.air_used),
            cell(e.peak_pressure_gauge * 1e-3),
            cell(e.cost)
        );
    }
    text
}

/// A swarm's progress: a header line, then `iteration,best` per iteration.
pub fn history_csv(header: &str, history: &[(f64, f64)]) -> String {
    let mut csv = format!("{header}\n");
    for (i, h) in history {
        let _ = writeln!(csv, "{i},{h}");
    }
    csv
}

/// The findings as `summary.json` entries (`value` null when there is none or it is not finite).
pub fn findings_json(findings: &[Finding]) -> serde_json::Value {
    findings
        .iter()
        .map(|f| {
            serde_json::json!({"study": f.study, "finding": f.finding, "thesis": f.thesis, "ours": f.ours,
                   "value": f.value.filter(|v| v.is_finite()), "verdict": f.verdict()})
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_rows_follow_the_header() {
        assert_eq!(
            history_csv("iteration,best", &[(0.0, 0.1), (1.0, 0.25)]),
            "iteration,best\n0,0.1\n1,0.25\n"
        );
    }

    #[test]
    fn a_measure_without_value_is_an_empty_cell_never_nan() {
        assert_eq!(cell(f64::NAN), "");
        assert_eq!(cell(0.25), "0.25");
        assert_eq!(cell(-1000.0), "-1000");
    }

    #[test]
    fn findings_keep_their_verdict_and_drop_non_finite_values() {
        let f = |value, agrees| Finding {
            study: "pulley",
            finding: "best radius",
            thesis: "4.5 cm".into(),
            ours: "4.4 cm".into(),
            value,
            agrees,
        };
        let j = findings_json(&[f(Some(0.044), true), f(Some(f64::NAN), false)]);
        assert_eq!(j[0]["verdict"], "agrees");
        assert_eq!(j[0]["value"], 0.044);
        assert_eq!(j[1]["verdict"], "differs");
        assert!(j[1]["value"].is_null());
    }
}
