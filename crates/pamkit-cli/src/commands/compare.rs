//! `pamkit compare`: a measured time series against a simulated one (thesis §5.2,
//! Tables 5.2–5.3) — the time offset that aligns them, each channel's RMS error, the thesis'
//! summary groups, and one overlay plot per channel.

use crate::output::{OutDir, write_atomic, write_csv_text, write_json};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use pamkit::compare::outputs::{OFFSET_CONVENTION, comparison_csv, comparison_json};
use pamkit::compare::{CompareError, Comparison, Settings, TimeSeries, compare, quantity_of, unit_of};
use pamkit::units::{self, Dimension};
use pamkit_report::{LinePlot, LineStyle, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `pamkit compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The measured series: CSV with a `time_s` column (s) and numeric columns named with their
    /// unit, e.g. the valve controller's log (`knee_r_pressure_kPa`, `valve_knee_r`, …).
    pub measured: PathBuf,
    /// The simulated series, e.g. `pamkit simulate`'s trajectory.csv.
    pub simulated: PathBuf,
    /// Compare only these columns, comma-separated; `*` matches any text
    /// (`*_pressure_kPa,*_angle_rad`). Default: every numeric column both files have.
    #[arg(long)]
    pub columns: Option<String>,
    /// The largest time offset searched, either way (bare numbers in s).
    #[arg(long, default_value = "200 ms", allow_hyphen_values = true)]
    pub max_offset: String,
    /// The root link whose `<root>_x_m` and `<root>_z_m` columns give the torso location RMSE
    /// and the jump height.
    #[arg(long, default_value = "torso")]
    pub root: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/compare")]
    pub out: PathBuf,
}

/// Run `pamkit compare`.
pub fn run(a: &CompareArgs) -> Result<()> {
    let max_offset = units::parse(&a.max_offset, Dimension::Time).map_err(|e| anyhow!("--max-offset: {e}"))?;
    if !(0.0..=60.0).contains(&max_offset) {
        bail!("--max-offset: {:?} must be between 0 and 60 s", a.max_offset);
    }
    let measured = read_series(&a.measured)?;
    let simulated = read_series(&a.simulated)?;
    let settings = Settings {
        columns: a
            .columns
            .as_ref()
            .map(|c| c.split(',').map(|s| s.trim().to_string()).collect()),
        max_offset,
        root: a.root.clone(),
    };
    let out = OutDir::create("--out", &a.out)?;
    let c = compare(&measured, &simulated, &settings).map_err(|e| match e {
        CompareError::Columns(m) => anyhow!("--columns: {m}"),
        other => anyhow!(other),
    })?;
    write_comparison(&c, &measured, &simulated, &out, "")?;
    out.commit()?;
    print!("{}", report(&c, &a.out));
    Ok(())
}

/// Write `compare.json`, `compare.csv` and one overlay plot per channel into `out`, under the
/// relative folder `sub` ("" for the folder itself).
pub fn write_comparison(
    c: &Comparison,
    measured: &TimeSeries,
    simulated: &TimeSeries,
    out: &OutDir,
    sub: &str,
) -> Result<()> {
    let path = |name: &str| out.path(Path::new(sub).join(name));
    if !sub.is_empty() {
        std::fs::create_dir_all(out.path(sub)).with_context(|| format!("cannot create {}", out.path(sub).display()))?;
    }
    write_json(&path("compare.json"), &comparison_json(c))?;
    write_csv_text(&path("compare.csv"), &comparison_csv(c))?;
    let mut taken: Vec<String> = Vec::new();
    for ch in &c.channels {
        let name = plot_name(&ch.column, &mut taken);
        let svg = overlay(c, measured, simulated, &ch.column);
        write_atomic(&path(&format!("{name}.svg")), svg.as_bytes())?;
    }
    Ok(())
}

/// Read and parse one input file.
fn read_series(path: &Path) -> Result<TimeSeries> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(TimeSeries::parse(&text, &path.display().to_string())?)
}

/// A file name (without `.svg`) for a column's plot: its name with anything but letters,
/// digits, `_`, `-` and `.` replaced by `_`, made unique among `taken`.
fn plot_name(column: &str, taken: &mut Vec<String>) -> String {
    let base: String = column
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let mut name = base.clone();
    let mut k = 2;
    while taken.contains(&name) {
        name = format!("{base}_{k}");
        k += 1;
    }
    taken.push(name.clone());
    name
}

/// The overlay plot of one channel: measured against time, and the simulated series shifted
/// by the offset (drawn at t + τ, since measured(t) ≈ simulated(t − τ)).
fn overlay(c: &Comparison, measured: &TimeSeries, simulated: &TimeSeries, column: &str) -> String {
    let tau = c.fit.offset;
    let points = |s: &TimeSeries, shift: f64| -> Vec<(f64, f64)> {
        s.column(column).map_or_else(Vec::new, |col| {
            s.time
                .iter()
                .zip(&col.values)
                .map(|(t, y)| ((t + shift) * 1e3, *y))
                .collect()
        })
    };
    let unit = unit_of(column);
    let y_label = if unit.is_empty() {
        quantity_of(column).replace('_', " ")
    } else {
        format!("{} ({unit})", quantity_of(column).replace('_', " "))
    };
    let rms = c
        .channels
        .iter()
        .find(|ch| ch.column == column)
        .map_or_else(String::new, |ch| format!(": RMS {} {unit}", sig(ch.at_offset.rms)));
    LinePlot::new(
        &format!("{column}{rms} at {:+.2} ms", tau * 1e3),
        "time (ms, measured clock)",
        &y_label,
    )
    .series(Series::new("measured", points(measured, 0.0)))
    .series(
        Series::new(
            &format!("simulated, shifted by {:+.2} ms", tau * 1e3),
            points(simulated, tau),
        )
        .style(LineStyle::Dashed),
    )
    .to_svg()
}

/// `x` with four significant digits, plainly where that reads well, else in exponent form.
fn sig(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// What the command prints: the inputs, the offset, a table of channels, the thesis groups
/// and the files written.
pub fn report(c: &Comparison, out: &Path) -> String {
    let mut s = String::new();
    for (what, i) in [("measured ", &c.measured), ("simulated", &c.simulated)] {
        let _ = writeln!(
            s,
            "{what} {}: {} rows, {:.3}–{:.3} s, every {:.3} ms",
            i.source_name,
            i.rows,
            i.start_s,
            i.end_s,
            i.sample_interval_s * 1e3
        );
    }
    let mut reasons: Vec<(&str, usize)> = Vec::new();
    for k in &c.skipped {
        let r = k.reason.describe();
        match reasons.iter_mut().find(|(x, _)| *x == r) {
            Some((_, n)) => *n += 1,
            None => reasons.push((r, 1)),
        }
    }
    let reasons: Vec<String> = reasons.iter().map(|(r, n)| format!("{n} {r}")).collect();
    let _ = writeln!(
        s,
        "{} columns compared; {} skipped{}",
        c.channels.len(),
        c.skipped.len(),
        if reasons.is_empty() {
            String::new()
        } else {
            format!(" ({})", reasons.join(", "))
        }
    );
    let _ = writeln!(
        s,
        "offset {:+.2} ms ({}), searched ±{:.0} ms in {:.3} ms steps; {} samples over {:.3} s",
        c.fit.offset * 1e3,
        OFFSET_CONVENTION,
        c.max_offset * 1e3,
        c.fit.step * 1e3,
        c.fit.samples,
        c.fit.overlap
    );
    if c.fit.at_edge {
        let _ = writeln!(
            s,
            "warning: the best offset is at the end of the search: the series may be further apart (try a larger --max-offset)"
        );
    }
    let width = c
        .channels
        .iter()
        .map(|ch| ch.column.chars().count())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        s,
        "{:<width$}  {:<6} {:>11} {:>11} {:>11} {:>8}",
        "column", "unit", "RMS", "RMS at 0", "mean error", "samples"
    );
    for ch in &c.channels {
        let zero = ch.at_zero.map_or_else(|| "-".to_string(), |z| sig(z.rms));
        let _ = writeln!(
            s,
            "{:<width$}  {:<6} {:>11} {:>11} {:>11} {:>8}",
            ch.column,
            ch.unit,
            sig(ch.at_offset.rms),
            zero,
            sig(ch.at_offset.mean),
            ch.at_offset.samples
        );
    }
    let g = &c.groups;
    if let Some(mean) = g.mean_pressure_rms_kpa() {
        let each: Vec<String> = g
            .pressure
            .iter()
            .map(|p| format!("{} {:.2}", p.muscle, p.rms_kpa))
            .collect();
        let _ = writeln!(s, "muscle pressure RMS (kPa): {}; mean {mean:.2}", each.join(", "));
    }
    if let Some(mean) = g.mean_angle_rms_deg() {
        let each: Vec<String> = g
            .angle
            .iter()
            .map(|a| format!("{} {:.2}", a.joint, a.rms_deg()))
            .collect();
        let _ = writeln!(s, "joint angle RMS (deg): {}; mean {mean:.2}", each.join(", "));
    }
    if let Some(t) = &g.torso_location {
        let _ = writeln!(
            s,
            "torso location RMSE {:.2} cm ({}, {})",
            t.rmse_m * 100.0,
            t.x_column,
            t.z_column
        );
    }
    if let Some(j) = &g.jump_height {
        let _ = writeln!(
            s,
            "jump height error {:+.2} cm ({} rose {:.2} cm measured, {:.2} cm simulated; highest {:.3} m and {:.3} m)",
            j.error_m() * 100.0,
            j.column,
            j.measured_m * 100.0,
            j.simulated_m * 100.0,
            j.measured_highest_m,
            j.simulated_highest_m
        );
    }
    let _ = writeln!(
        s,
        "wrote {}/compare.json, compare.csv and {} plots ({}/*.svg)",
        out.display(),
        c.channels.len(),
        out.display()
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(sig(0.0), "0");
        assert_eq!(sig(1.0), "1.000");
        assert_eq!(sig(-12.3456), "-12.35");
        assert_eq!(sig(0.0123456), "0.01235");
        assert_eq!(sig(1234.4), "1234");
        assert_eq!(sig(1.5e-7), "1.500e-7");
    }

    #[test]
    fn plot_names_are_safe_and_unique() {
        let mut taken = Vec::new();
        assert_eq!(plot_name("knee_r_pressure_kPa", &mut taken), "knee_r_pressure_kPa");
        assert_eq!(plot_name("knee_r_pressure_kPa", &mut taken), "knee_r_pressure_kPa_2");
        assert_eq!(plot_name("a/b c", &mut taken), "a_b_c");
        assert_eq!(plot_name("a:b c", &mut taken), "a_b_c_2");
    }
}
