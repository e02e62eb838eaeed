//! Measured against simulated time series, as thesis §5.2 compares real and simulated jumps
//! (Tables 5.2–5.3): match columns by name, find the time offset that best aligns the two,
//! and report each channel's RMS error and the thesis' summary groups.
//!
//! Everything here is in memory: [`TimeSeries::parse`] reads CSV *text* (the caller reads the
//! file), [`compare`] aligns and measures, [`outputs`] turns the result into `compare.json` and
//! `compare.csv` text.
//!
//! - Columns are matched by exact name; `time_s` is the time axis. Columns in only one series,
//!   or holding text in either, are skipped and listed ([`Skipped`]); a measured log's
//!   `valve_<joint>` columns have no simulated partner and are skipped that way.
//! - The offset τ follows the convention **measured(t) ≈ simulated(t − τ)** ([`align`]): a
//!   positive τ is a measured log that runs late. Each channel's error in the alignment cost is
//!   divided by the simulated channel's range (if that is below [`MIN_RANGE`], the measured
//!   one's; if that is too, 1), so kPa and rad weigh alike. The two series must overlap by at
//!   least [`MIN_OVERLAP_FRACTION`] of the shorter one's duration at any offset the search
//!   accepts.
//! - The offset minimises squared errors, biases included: a constant bias on a channel that
//!   rises or falls over the overlap can be traded in part for a shift, so a biased sensor
//!   pulls the offset a little (1 kPa on one of eleven channels of a simulated jump: 0.04 ms).
//! - Errors are measured − simulated, in the column's unit, over the measured samples inside
//!   the shifted simulated series that have a value in both (an empty cell has none) ([`rms`]).

pub mod align;
pub mod outputs;
pub mod rms;
pub mod table;

use crate::calib::table::TableError;
pub use align::{OffsetFit, Search};
pub use rms::{ErrorStats, ThesisGroups};
pub use table::{Column, TIME_COLUMN, TimeSeries, quantity_of, unit_of};

/// The least time two series must overlap at an accepted offset, as a fraction of the
/// shorter series' duration.
pub const MIN_OVERLAP_FRACTION: f64 = 0.5;

/// Why two series cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// A file is not a readable time series (names the file, line and column).
    #[error(transparent)]
    File(#[from] TableError),
    /// The column selection names a column the two series do not both have as numbers.
    #[error("{0}")]
    Columns(String),
    /// The series share no numeric column, or no offset overlaps them enough.
    #[error("{0}")]
    Mismatch(String),
}

/// How to compare two series.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Compare only these columns: names, where `*` matches any text (`*_pressure_kPa`);
    /// `None` compares every numeric column the two series share.
    pub columns: Option<Vec<String>>,
    /// The largest offset searched either way, s.
    pub max_offset: f64,
    /// The root link whose `<root>_x_m` and `<root>_z_m` columns are the torso location.
    pub root: String,
}

impl Default for Settings {
    /// Every common column, offsets within ±200 ms, the built-in robot's root link `torso`.
    fn default() -> Self {
        Self {
            columns: None,
            max_offset: 0.2,
            root: "torso".into(),
        }
    }
}

/// Why a column was not compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// Only the measured series has it.
    OnlyInMeasured,
    /// Only the simulated series has it.
    OnlyInSimulated,
    /// Both have it, and it holds text (no number) in the marked ones.
    Text {
        /// Text in the measured series.
        measured: bool,
        /// Text in the simulated series.
        simulated: bool,
    },
    /// Both have it as numbers, but the column selection left it out.
    NotSelected,
}

impl SkipReason {
    /// The reason in words, e.g. "only in the measured file".
    pub fn describe(self) -> &'static str {
        match self {
            Self::OnlyInMeasured => "only in the measured file",
            Self::OnlyInSimulated => "only in the simulated file",
            Self::Text {
                measured: true,
                simulated: true,
            } => "text in both files",
            Self::Text { measured: true, .. } => "text in the measured file",
            Self::Text { .. } => "text in the simulated file",
            Self::NotSelected => "not selected",
        }
    }
}

/// A column that was not compared, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The column name.
    pub column: String,
    /// Why it was skipped.
    pub reason: SkipReason,
}

/// What a compared series looked like.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesInfo {
    /// Its source (file) name.
    pub source_name: String,
    /// Its number of samples.
    pub rows: usize,
    /// Its first sample time, s.
    pub start_s: f64,
    /// Its last sample time, s.
    pub end_s: f64,
    /// Its median sample interval, s.
    pub sample_interval_s: f64,
}

impl SeriesInfo {
    /// The summary of `s`.
    fn of(s: &TimeSeries) -> Self {
        Self {
            source_name: s.source_name.clone(),
            rows: s.time.len(),
            start_s: s.time.first().copied().unwrap_or(0.0),
            end_s: s.time.last().copied().unwrap_or(0.0),
            sample_interval_s: s.sample_interval(),
        }
    }
}

/// One compared channel's errors, in its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelReport {
    /// The column name.
    pub column: String,
    /// Its unit as shown ([`unit_of`]; empty for none).
    pub unit: &'static str,
    /// The error at the best offset.
    pub at_offset: ErrorStats,
    /// The error at zero offset (`None` if the series do not overlap without a shift).
    pub at_zero: Option<ErrorStats>,
    /// The scale of its errors in the alignment cost (see the module docs).
    pub scale: f64,
}

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The measured series.
    pub measured: SeriesInfo,
    /// The simulated series.
    pub simulated: SeriesInfo,
    /// The best offset (measured(t) ≈ simulated(t − τ)) and its search.
    pub fit: OffsetFit,
    /// The largest offset searched either way, s.
    pub max_offset: f64,
    /// The least overlap an offset had to leave, s.
    pub min_overlap: f64,
    /// The normalised cost at zero offset, if the series overlap there.
    pub cost_at_zero: Option<f64>,
    /// The compared channels, in selection order.
    pub channels: Vec<ChannelReport>,
    /// The thesis' summary groups.
    pub groups: ThesisGroups,
    /// The columns not compared.
    pub skipped: Vec<Skipped>,
    /// The root link used for the torso location and jump height.
    pub root: String,
}

/// Whether `name` matches `pattern`, in which `*` matches any text (possibly none).
pub fn matches_pattern(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let [first, middle @ .., last] = parts.as_slice() else {
        return pattern == name;
    };
    let Some(mut rest) = name.strip_prefix(first) else {
        return false;
    };
    for part in middle {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

/// Names for a message: all of them, or the first 12 and how many more.
fn listing(names: &[&str]) -> String {
    /// How many names a message shows.
    const SHOWN: usize = 12;
    if names.is_empty() {
        return "none".into();
    }
    let mut s = names[..names.len().min(SHOWN)].join(", ");
    if names.len() > SHOWN {
        s.push_str(&format!(" … ({} more)", names.len() - SHOWN));
    }
    s
}

/// Compare `measured` with `simulated` (see the module docs).
pub fn compare(measured: &TimeSeries, simulated: &TimeSeries, settings: &Settings) -> Result<Comparison, CompareError> {
    let (common, mut skipped) = match_columns(measured, simulated);
    let selected = select(&common, &skipped, settings.columns.as_deref())?;
    if selected.is_empty() {
        /// The numeric columns of `s`, by name.
        fn numeric(s: &TimeSeries) -> Vec<&str> {
            s.columns.iter().map(|c| c.name.as_str()).collect()
        }
        return Err(CompareError::Mismatch(format!(
            "no numeric column other than {TIME_COLUMN} is in both files: {} has {}; {} has {}",
            measured.source_name,
            listing(&numeric(measured)),
            simulated.source_name,
            listing(&numeric(simulated))
        )));
    }
    skipped.extend(common.iter().filter(|c| !selected.contains(c)).map(|c| Skipped {
        column: c.to_string(),
        reason: SkipReason::NotSelected,
    }));
    let pairs: Vec<(&Column, &Column)> = selected
        .iter()
        .filter_map(|name| Some((measured.column(name)?, simulated.column(name)?)))
        .collect();
    let channels: Vec<align::Channel<'_>> = pairs
        .iter()
        .map(|(m, s)| align::Channel {
            measured: &m.values,
            simulated: &s.values,
            scale: scale(&s.values, &m.values),
        })
        .collect();
    let al = align::Alignment {
        measured_time: &measured.time,
        simulated_time: &simulated.time,
        channels,
    };
    let min_overlap = MIN_OVERLAP_FRACTION * measured.duration().min(simulated.duration());
    let search = Search {
        max_offset: settings.max_offset,
        step: measured.sample_interval().min(simulated.sample_interval()),
        min_overlap,
    };
    let fit = al.best_offset(&search).map_err(|e| {
        CompareError::Mismatch(format!(
            "{e} (measured {:.3}–{:.3} s, simulated {:.3}–{:.3} s)",
            measured.time.first().copied().unwrap_or(0.0),
            measured.time.last().copied().unwrap_or(0.0),
            simulated.time.first().copied().unwrap_or(0.0),
            simulated.time.last().copied().unwrap_or(0.0),
        ))
    })?;
    let cost_at_zero = al.cost(0.0, &mut Vec::new()).map(|(c, _)| c);
    let mut reports = Vec::with_capacity(pairs.len());
    for ((m, s), ch) in pairs.iter().zip(&al.channels) {
        let stats = |tau: f64| rms::error_stats(&measured.time, &m.values, &simulated.time, &s.values, tau);
        let at_offset = stats(fit.offset).ok_or_else(|| {
            CompareError::Mismatch(format!(
                "column \"{}\": no sample has a value in both files where they overlap",
                m.name
            ))
        })?;
        reports.push(ChannelReport {
            column: m.name.clone(),
            unit: unit_of(&m.name),
            at_offset,
            at_zero: stats(0.0),
            scale: ch.scale,
        });
    }
    let groups = rms::thesis_groups(&reports, measured, simulated, &settings.root);
    Ok(Comparison {
        measured: SeriesInfo::of(measured),
        simulated: SeriesInfo::of(simulated),
        fit,
        max_offset: settings.max_offset,
        min_overlap,
        cost_at_zero,
        channels: reports,
        groups,
        skipped,
        root: settings.root.clone(),
    })
}

/// The smallest range, in a column's own unit, that counts as a varying channel: below it a
/// channel is numerically constant (a planar robot's `torso_x_m` holds round-off near 1e-16 m),
/// and dividing by its range would give round-off the weight of a real signal.
pub const MIN_RANGE: f64 = 1e-9;

/// The error scale of a channel: the simulated range, else the measured range, else 1 (see
/// [`MIN_RANGE`]).
fn scale(simulated: &[f64], measured: &[f64]) -> f64 {
    let range = |v: &[f64]| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
        hi - lo
    };
    [range(simulated), range(measured)]
        .into_iter()
        .find(|r| r.is_finite() && *r >= MIN_RANGE)
        .unwrap_or(1.0)
}

/// The numeric columns both series have (in measured order), and every other column with
/// why it is skipped (measured order, then the simulated series' own).
fn match_columns<'a>(measured: &'a TimeSeries, simulated: &'a TimeSeries) -> (Vec<&'a str>, Vec<Skipped>) {
    let has = |s: &TimeSeries, n: &str| s.column(n).is_some() || s.text_columns.iter().any(|t| t == n);
    let is_text = |s: &TimeSeries, n: &str| s.text_columns.iter().any(|t| t == n);
    let mut names: Vec<&str> = Vec::new();
    for s in [measured, simulated] {
        for n in s
            .columns
            .iter()
            .map(|c| c.name.as_str())
            .chain(s.text_columns.iter().map(String::as_str))
        {
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    let mut common = Vec::new();
    let mut skipped = Vec::new();
    for n in names {
        let reason = match (has(measured, n), has(simulated, n)) {
            (true, false) => Some(SkipReason::OnlyInMeasured),
            (false, _) => Some(SkipReason::OnlyInSimulated),
            _ if is_text(measured, n) || is_text(simulated, n) => Some(SkipReason::Text {
                measured: is_text(measured, n),
                simulated: is_text(simulated, n),
            }),
            _ => None,
        };
        match reason {
            Some(reason) => skipped.push(Skipped {
                column: n.to_string(),
                reason,
            }),
            None => common.push(n),
        }
    }
    (common, skipped)
}

/// The common columns `patterns` select, in pattern order (each column once); every common
/// column without a selection. A pattern that selects nothing is an error naming it.
fn select<'a>(
    common: &[&'a str],
    skipped: &[Skipped],
    patterns: Option<&[String]>,
) -> Result<Vec<&'a str>, CompareError> {
    let Some(patterns) = patterns else {
        return Ok(common.to_vec());
    };
    let patterns: Vec<&str> = patterns.iter().map(|p| p.trim()).filter(|p| !p.is_empty()).collect();
    if patterns.is_empty() {
        return Err(CompareError::Columns(format!(
            "no column named; the common columns are: {}",
            listing(common)
        )));
    }
    let mut selected: Vec<&str> = Vec::new();
    for p in patterns {
        let found: Vec<&str> = common.iter().copied().filter(|c| matches_pattern(p, c)).collect();
        if found.is_empty() {
            let why = if p == TIME_COLUMN {
                "is the time axis of both files, not a channel".to_string()
            } else if let Some(s) = skipped.iter().find(|s| s.column == p) {
                format!("is {}", s.reason.describe())
            } else if p.contains('*') {
                "matches no column of both files".to_string()
            } else {
                "is not a column of both files".to_string()
            };
            return Err(CompareError::Columns(format!(
                "\"{p}\" {why}; the common columns are: {}",
                listing(common)
            )));
        }
        for c in found {
            if !selected.contains(&c) {
                selected.push(c);
            }
        }
    }
    Ok(selected)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A series named `name` at times `t` with one column per `(name, f)`.
    fn series(name: &str, t: &[f64], cols: &[(&str, &dyn Fn(f64) -> f64)]) -> TimeSeries {
        let columns = cols
            .iter()
            .map(|(n, f)| Column {
                name: n.to_string(),
                values: t.iter().map(|&t| f(t)).collect(),
            })
            .collect();
        TimeSeries::new(name, t.to_vec(), columns).unwrap()
    }

    /// A knee pressure, kPa: an inflate-and-vent pulse, back where it started. A constant
    /// bias on a channel that ends where it began cannot be traded for a shift; one on a
    /// channel that rises can (the least-squares offset then moves a little; see the module
    /// docs).
    fn pressure(t: f64) -> f64 {
        290.0 * (-((t - 0.2) / 0.05).powi(2)).exp()
    }

    /// A hip angle, rad: a smooth swing from −1 to 0.2.
    fn angle(t: f64) -> f64 {
        -1.0 + 1.2 * (1.0 - (-(t / 0.12).powi(2)).exp())
    }

    /// A torso height, m: at rest until 0, then rising 0.5 m and levelling off.
    fn torso_z(t: f64) -> f64 {
        0.8 + 0.5 * (1.0 - (-(t.max(0.0) / 0.1).powi(2)).exp())
    }

    /// A torso sway, m.
    fn torso_x(t: f64) -> f64 {
        0.01 * (8.0 * t).sin()
    }

    /// Four columns of the functions above, `shift` s late, plus `bias` kPa on the pressure.
    fn jump(name: &str, t: &[f64], shift: f64, bias: f64) -> TimeSeries {
        series(
            name,
            t,
            &[
                ("knee_r_pressure_kPa", &|t| pressure(t - shift) + bias),
                ("hip_r_angle_rad", &|t| angle(t - shift)),
                ("torso_x_m", &|t| torso_x(t - shift)),
                ("torso_z_m", &|t| torso_z(t - shift)),
            ],
        )
    }

    /// `i` milliseconds, in s.
    fn ms(i: i32) -> f64 {
        1e-3 * f64::from(i)
    }

    #[test]
    fn identical_inputs_give_zero_offset_and_zero_error() {
        let t: Vec<f64> = (0..400).map(ms).collect();
        let a = jump("a.csv", &t, 0.0, 0.0);
        let c = compare(&a, &a, &Settings::default()).unwrap();
        assert_eq!(c.fit.offset, 0.0);
        assert_eq!(c.fit.cost, 0.0);
        assert_eq!(c.cost_at_zero, Some(0.0));
        for ch in &c.channels {
            assert_eq!(ch.at_offset.rms, 0.0, "{}", ch.column);
            assert_eq!(ch.at_offset.samples, 400);
        }
        assert_eq!(c.groups.torso_location.as_ref().map(|l| l.rmse_m), Some(0.0));
        assert_eq!(c.groups.jump_height.as_ref().map(|j| j.error_m()), Some(0.0));
        assert!(c.skipped.is_empty());
    }

    #[test]
    fn a_late_noisy_log_with_a_biased_sensor_is_aligned_and_its_bias_is_the_rms() {
        // The log runs 37 ms late on its own 1.3 ms clock; its knee pressure reads 5 kPa high
        // with ±1 kPa of noise.
        let ts: Vec<f64> = (0..500).map(ms).collect();
        let tm: Vec<f64> = (0..380).map(|i| 0.4e-3 + 1.3e-3 * f64::from(i)).collect();
        let sim = jump("sim.csv", &ts, 0.0, 0.0);
        let mut log = jump("log.csv", &tm, 0.037, 5.0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for v in &mut log.columns[0].values {
            *v += rng.random_range(-1.0..1.0);
        }
        let c = compare(&log, &sim, &Settings::default()).unwrap();
        assert!(
            (c.fit.offset - 0.037).abs() < 0.1e-3,
            "offset {} ms",
            c.fit.offset * 1e3
        );
        let p = &c.channels[0];
        assert_eq!((p.column.as_str(), p.unit), ("knee_r_pressure_kPa", "kPa"));
        // RMS of bias + uniform noise: √(b² + 1/3).
        let expected = (25.0f64 + 1.0 / 3.0).sqrt();
        assert!((p.at_offset.rms - expected).abs() < 0.05, "{:?}", p.at_offset);
        assert!((p.at_offset.mean - 5.0).abs() < 0.1, "{:?}", p.at_offset);
        assert!(p.at_zero.unwrap().rms > 10.0 * p.at_offset.rms);
        for ch in &c.channels[1..] {
            assert!(ch.at_offset.rms < 1e-3 * ch.scale, "{}: {:?}", ch.column, ch.at_offset);
        }
        assert_eq!(c.groups.pressure.len(), 1);
        assert_eq!(c.groups.pressure[0].muscle, "knee_r");
        assert_eq!(c.groups.angle[0].joint, "hip_r");
        assert!(c.groups.torso_location.as_ref().unwrap().rmse_m < 1e-4);
        // The late log's rise is the same jump, measured over its own samples.
        let jh = c.groups.jump_height.unwrap();
        assert!(jh.error_m().abs() < 1e-3, "{jh:?}");
    }

    #[test]
    fn samples_without_a_value_are_left_out_of_their_channel_only() {
        let t: Vec<f64> = (0..300).map(ms).collect();
        let sim = jump("sim.csv", &t, 0.0, 0.0);
        let mut log = jump("log.csv", &t, 0.010, 0.0);
        for v in &mut log.columns[1].values[100..150] {
            *v = f64::NAN;
        }
        let c = compare(&log, &sim, &Settings::default()).unwrap();
        assert!((c.fit.offset - 0.010).abs() < 1e-4, "{}", c.fit.offset);
        assert_eq!(c.channels[0].at_offset.samples, 290);
        assert_eq!(c.channels[1].at_offset.samples, 240);
        assert!(c.channels.iter().all(|ch| ch.at_offset.rms < 1e-3 * ch.scale));
    }

    #[test]
    fn a_constant_bias_gives_an_rms_of_the_bias_at_the_best_offset() {
        let t: Vec<f64> = (0..400).map(ms).collect();
        let sim = jump("sim.csv", &t, 0.0, 0.0);
        for b in [2.0, -7.5] {
            let log = jump("log.csv", &t, 0.0, b);
            let c = compare(&log, &sim, &Settings::default()).unwrap();
            let p = &c.channels[0];
            assert_eq!(p.at_zero.unwrap().rms, f64::abs(b), "exactly |b| without a shift");
            assert!(
                (p.at_offset.rms - f64::abs(b)).abs() < 1e-3 * f64::abs(b),
                "{b}: offset {} ms, {:?}",
                c.fit.offset * 1e3,
                p.at_offset
            );
            assert!(c.fit.offset.abs() < 1e-5, "{}", c.fit.offset);
        }
    }

    #[test]
    fn columns_are_matched_by_name_and_the_rest_listed_as_skipped() {
        let t: Vec<f64> = (0..50).map(ms).collect();
        let mut log = series(
            "log.csv",
            &t,
            &[
                ("knee_r_pressure_kPa", &pressure),
                ("valve_knee_r", &|t| if t < 0.02 { 1.0 } else { -1.0 }),
                ("phase", &|_| 0.0),
            ],
        );
        log.columns.pop();
        log.text_columns.push("phase".into());
        let mut sim = jump("sim.csv", &t, 0.0, 0.0);
        sim.text_columns.push("phase".into());
        let c = compare(&log, &sim, &Settings::default()).unwrap();
        let names: Vec<&str> = c.channels.iter().map(|c| c.column.as_str()).collect();
        assert_eq!(names, ["knee_r_pressure_kPa"]);
        let skipped: Vec<(&str, &str)> = c
            .skipped
            .iter()
            .map(|s| (s.column.as_str(), s.reason.describe()))
            .collect();
        assert_eq!(
            skipped,
            [
                ("valve_knee_r", "only in the measured file"),
                ("phase", "text in both files"),
                ("hip_r_angle_rad", "only in the simulated file"),
                ("torso_x_m", "only in the simulated file"),
                ("torso_z_m", "only in the simulated file"),
            ]
        );
        assert!(c.groups.torso_location.is_none() && c.groups.jump_height.is_none());
    }

    #[test]
    fn a_selection_names_columns_or_patterns_and_an_unknown_one_is_an_error() {
        let t: Vec<f64> = (0..100).map(ms).collect();
        let a = jump("a.csv", &t, 0.0, 0.0);
        let pick = |p: &[&str]| Settings {
            columns: Some(p.iter().map(|s| s.to_string()).collect()),
            ..Settings::default()
        };
        let c = compare(&a, &a, &pick(&["torso_*", "hip_r_angle_rad", "torso_z_m"])).unwrap();
        let names: Vec<&str> = c.channels.iter().map(|c| c.column.as_str()).collect();
        assert_eq!(names, ["torso_x_m", "torso_z_m", "hip_r_angle_rad"]);
        assert_eq!(c.skipped.len(), 1);
        assert_eq!(c.skipped[0].reason, SkipReason::NotSelected);
        let e = compare(&a, &a, &pick(&["knee_l_pressure_kPa"])).unwrap_err();
        assert!(matches!(e, CompareError::Columns(_)));
        let e = e.to_string();
        assert!(
            e.contains("\"knee_l_pressure_kPa\" is not a column of both files")
                && e.contains("knee_r_pressure_kPa, hip_r_angle_rad, torso_x_m, torso_z_m"),
            "{e}"
        );
        let e = compare(&a, &a, &pick(&["time_s"])).unwrap_err().to_string();
        assert!(e.contains("time axis"), "{e}");
        let e = compare(&a, &a, &pick(&["*_deg"])).unwrap_err().to_string();
        assert!(e.contains("matches no column"), "{e}");
        assert!(matches_pattern("*_pressure_kPa", "knee_r_pressure_kPa"));
        assert!(matches_pattern("knee*_kPa", "knee_r_pressure_kPa"));
        assert!(matches_pattern("*", "x"));
        assert!(!matches_pattern("*_kPa", "knee_r_angle_rad"));
        assert!(!matches_pattern("a*a", "a"));
    }

    #[test]
    fn no_common_column_or_no_overlap_is_an_error_saying_so() {
        let t: Vec<f64> = (0..100).map(ms).collect();
        let a = series("a.csv", &t, &[("p_kPa", &pressure)]);
        let b = series("b.csv", &t, &[("q_kPa", &pressure)]);
        let e = compare(&a, &b, &Settings::default()).unwrap_err().to_string();
        assert!(
            e.contains("no numeric column other than time_s is in both files")
                && e.contains("a.csv has p_kPa")
                && e.contains("b.csv has q_kPa"),
            "{e}"
        );
        let later: Vec<f64> = t.iter().map(|t| t + 5.0).collect();
        let c = series("c.csv", &later, &[("p_kPa", &pressure)]);
        let e = compare(&c, &a, &Settings::default()).unwrap_err().to_string();
        assert!(
            e.contains("no offset within ±200.0 ms") && e.contains("measured 5.000–5.099 s"),
            "{e}"
        );
    }
}
