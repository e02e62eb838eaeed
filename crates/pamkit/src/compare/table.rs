//! Time series read from CSV text for [`super::compare`]: a `time_s` column, numeric columns
//! whose names end in their unit, and text columns that are set aside.
//!
//! The text is parsed in memory (the caller reads the file); every problem is a
//! [`TableError`] naming the source, the 1-based line and column, the value found and what was
//! expected. A column is *numeric* when any of its cells is a number, and then every cell must
//! be a finite number or empty; an empty cell is a sample without a value (as pamkit's own CSV
//! files write one), held as NaN. A column with no number in it (e.g. `contact_phase`,
//! `foot_r_mode`) is *text* and only listed. Every `time_s` cell must be a number. Lines
//! starting with `#` are comments.

use crate::calib::table::{LineIndex, TableError};

/// The time column every compared series has, in seconds.
pub const TIME_COLUMN: &str = "time_s";

/// Unit suffixes of column names and how they are shown, longest (compound) first so that
/// `hip_r_rate_rad_s` reads as rad/s, not s.
const UNIT_SUFFIXES: &[(&str, &str)] = &[
    ("rad_s2", "rad/s²"),
    ("rad_s", "rad/s"),
    ("m_s2", "m/s²"),
    ("m_s", "m/s"),
    ("N_m", "N·m"),
    ("kg_s", "kg/s"),
    ("kPa", "kPa"),
    ("Pa", "Pa"),
    ("psi", "psi"),
    ("rad", "rad"),
    ("deg", "deg"),
    ("mm", "mm"),
    ("cm3", "cm³"),
    ("cm", "cm"),
    ("m", "m"),
    ("ms", "ms"),
    ("s", "s"),
    ("kg", "kg"),
    ("g", "g"),
    ("N", "N"),
    ("W", "W"),
    ("V", "V"),
    ("mV", "mV"),
    ("K", "K"),
];

/// The unit suffix of a column name as written and as shown, e.g. `("rad_s", "rad/s")` for
/// `hip_r_rate_rad_s`; `None` when the name does not end in a known unit (`valve_knee_r`).
fn unit_suffix(name: &str) -> Option<(&'static str, &'static str)> {
    UNIT_SUFFIXES.iter().copied().find(|(suffix, _)| {
        name.strip_suffix(suffix)
            .is_some_and(|rest| rest.ends_with('_') && rest.len() > 1)
    })
}

/// The unit of a column, as shown: `knee_r_pressure_kPa` → `kPa`, `hip_r_torque_N_m` → `N·m`,
/// `valve_knee_r` → `` (no unit).
pub fn unit_of(name: &str) -> &'static str {
    unit_suffix(name).map_or("", |(_, shown)| shown)
}

/// A column name without its unit suffix: `knee_r_pressure_kPa` → `knee_r_pressure`; a name
/// with no known unit is returned whole.
pub fn quantity_of(name: &str) -> &str {
    match unit_suffix(name) {
        Some((suffix, _)) => &name[..name.len() - suffix.len() - 1],
        None => name,
    }
}

/// One numeric column of a [`TimeSeries`].
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The header as written, e.g. `knee_r_pressure_kPa`.
    pub name: String,
    /// One value per row, in the column's own unit (as written, not converted to SI); NaN
    /// where the row has no value (an empty cell).
    pub values: Vec<f64>,
}

/// A time series: strictly increasing times in seconds and numeric columns of one value per
/// time, plus the names of the text columns its file had.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// The file (or other source) name used in messages and reports.
    pub source_name: String,
    /// Sample times, s, strictly increasing, at least two.
    pub time: Vec<f64>,
    /// The numeric columns other than the time, in file order.
    pub columns: Vec<Column>,
    /// Columns holding no number (text such as `contact_phase`), in file order.
    pub text_columns: Vec<String>,
    /// The file line (1-based) of every row; empty for a series built in memory.
    pub lines: Vec<u64>,
}

/// A numeric-looking column while it is read: values and its first cell that is not a finite
/// number.
struct Reading {
    /// The header.
    name: String,
    /// Values so far (NaN where a cell was empty or bad).
    values: Vec<f64>,
    /// How many cells parsed as numbers (finite or not).
    numbers: usize,
    /// The first cell that is neither a finite number nor empty: line and what is wrong.
    first_bad: Option<(u64, String)>,
    /// The line of the first empty cell.
    first_empty: Option<u64>,
}

impl TimeSeries {
    /// A series built in memory; the same checks as [`TimeSeries::parse`] (at least two rows,
    /// finite and strictly increasing times, one value per time in every column: finite, or
    /// NaN for none), with rows counted from 1 in messages.
    pub fn new(source_name: &str, time: Vec<f64>, columns: Vec<Column>) -> Result<Self, TableError> {
        let series = Self {
            source_name: source_name.to_string(),
            time,
            columns,
            text_columns: Vec::new(),
            lines: Vec::new(),
        };
        series.check_rows()?;
        series.check_time()?;
        for (k, c) in series.columns.iter().enumerate() {
            if c.values.len() != series.time.len() {
                return Err(series.error(
                    None,
                    Some(k + 2),
                    format!(
                        "column \"{}\" has {} values for {} times",
                        c.name,
                        c.values.len(),
                        series.time.len()
                    ),
                ));
            }
            if let Some(row) = c.values.iter().position(|v| v.is_infinite()) {
                return Err(series.error(
                    series.line(row),
                    Some(k + 2),
                    format!(
                        "{} in column \"{}\" (row {}) is not a finite number",
                        c.values[row],
                        c.name,
                        row + 1
                    ),
                ));
            }
        }
        Ok(series)
    }

    /// Parse CSV text (a header line, then one row per sample); `source_name` names the file in
    /// every error, e.g. `log.csv:7:3: "abc" in column "knee_r_pressure_kPa" is not a number`.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, TableError> {
        let err = |line: Option<u64>, column: Option<usize>, message: String| TableError {
            source_name: source_name.to_string(),
            line,
            column,
            message,
        };
        let lines_of = LineIndex::new(text);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| {
                err(
                    e.position().map(|p| lines_of.line(p)),
                    None,
                    format!("unreadable header: {e}"),
                )
            })?
            .clone();
        let header_line = headers.position().map_or(1, |p| lines_of.line(p));
        let names: Vec<&str> = headers.iter().collect();
        if names.iter().all(|n| n.is_empty()) {
            return Err(err(
                None,
                None,
                format!("empty file: expected a header line such as \"{TIME_COLUMN},knee_r_pressure_kPa\""),
            ));
        }
        let time_index = check_header(&names).map_err(|(column, m)| err(Some(header_line), column, m))?;
        let mut reading: Vec<Reading> = names.iter().map(|n| Reading::new(n)).collect();
        let mut lines = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                err(
                    e.position().map(|p| lines_of.line(p)),
                    None,
                    format!("unreadable row: {e}"),
                )
            })?;
            let line = record.position().map_or(0, |p| lines_of.line(p));
            if record.len() == 1 && record.get(0) == Some("") {
                continue;
            }
            if record.len() != names.len() {
                return Err(err(
                    Some(line),
                    Some(record.len().min(names.len()) + 1),
                    format!(
                        "{} fields, expected {} (one per header column)",
                        record.len(),
                        names.len()
                    ),
                ));
            }
            for (cell, col) in record.iter().zip(&mut reading) {
                col.push(cell, line);
            }
            lines.push(line);
        }
        match lines.as_slice() {
            [] => {
                return Err(err(
                    None,
                    None,
                    "no data rows after the header: expected at least 2 samples".into(),
                ));
            }
            [only] => {
                return Err(err(
                    Some(*only),
                    None,
                    "only one data row: expected at least 2 samples".into(),
                ));
            }
            _ => {}
        }
        if let Some((line, column, message)) = first_bad_cell(&reading, time_index) {
            return Err(err(Some(line), Some(column), message));
        }
        let mut series = Self {
            source_name: source_name.to_string(),
            time: Vec::new(),
            columns: Vec::new(),
            text_columns: Vec::new(),
            lines,
        };
        for (k, col) in reading.into_iter().enumerate() {
            if k == time_index {
                series.time = col.values;
            } else if col.numbers == 0 {
                series.text_columns.push(col.name);
            } else {
                series.columns.push(Column {
                    name: col.name,
                    values: col.values,
                });
            }
        }
        series.check_time_at(time_index + 1)?;
        Ok(series)
    }

    /// The numeric column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The median interval between samples, s (robust to an odd last sample).
    pub fn sample_interval(&self) -> f64 {
        let mut dt: Vec<f64> = self.time.windows(2).map(|w| w[1] - w[0]).collect();
        dt.sort_by(f64::total_cmp);
        dt.get(dt.len() / 2).copied().unwrap_or(0.0)
    }

    /// The time from the first to the last sample, s.
    pub fn duration(&self) -> f64 {
        match (self.time.first(), self.time.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The file line of row `row` (0-based), or `None` for a series built in memory.
    fn line(&self, row: usize) -> Option<u64> {
        self.lines.get(row).copied()
    }

    /// An error at `line` and `column` of this series; a series built in memory names the
    /// row instead of the line.
    fn error(&self, line: Option<u64>, column: Option<usize>, message: String) -> TableError {
        TableError {
            source_name: self.source_name.clone(),
            line,
            column,
            message,
        }
    }

    /// At least two rows.
    fn check_rows(&self) -> Result<(), TableError> {
        if self.time.len() < 2 {
            return Err(self.error(None, None, format!("{} samples: expected at least 2", self.time.len())));
        }
        Ok(())
    }

    /// Finite, strictly increasing times (time in column 1 of a series built in memory).
    fn check_time(&self) -> Result<(), TableError> {
        self.check_time_at(1)
    }

    /// Finite, strictly increasing times; `column` is the time column's 1-based position.
    fn check_time_at(&self, column: usize) -> Result<(), TableError> {
        let at = |row: usize| {
            if self.lines.is_empty() {
                format!(" (row {})", row + 1)
            } else {
                String::new()
            }
        };
        for (row, &t) in self.time.iter().enumerate() {
            if !t.is_finite() {
                return Err(self.error(
                    self.line(row),
                    Some(column),
                    format!("{TIME_COLUMN} {t}{} is not a finite number of seconds", at(row)),
                ));
            }
            if row > 0 && t <= self.time[row - 1] {
                let before = match self.line(row - 1) {
                    Some(l) => format!("line {l}"),
                    None => format!("row {row}"),
                };
                return Err(self.error(
                    self.line(row),
                    Some(column),
                    format!(
                        "{TIME_COLUMN} {t}{} is not after {} ({before}): times must increase strictly",
                        at(row),
                        self.time[row - 1]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Check the header's names (none empty, none repeated) and find the time column: its index,
/// or the 1-based column of the problem (if one) and what it is.
fn check_header(names: &[&str]) -> Result<usize, (Option<usize>, String)> {
    for (k, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err((
                Some(k + 1),
                "empty column name: expected a name such as \"knee_r_pressure_kPa\"".into(),
            ));
        }
        if let Some(first) = names[..k].iter().position(|n| n == name) {
            return Err((Some(k + 1), format!("column \"{name}\" repeats column {}", first + 1)));
        }
    }
    names.iter().position(|n| *n == TIME_COLUMN).ok_or_else(|| {
        (
            None,
            format!(
                "missing column \"{TIME_COLUMN}\" (the sample time in seconds); the header has: {}",
                names.join(", ")
            ),
        )
    })
}

/// The first cell that makes the table unreadable, as (line, 1-based column, message): in the
/// time column any cell that is not a finite number; elsewhere, in a column holding numbers,
/// the earliest cell that is neither a finite number nor empty.
fn first_bad_cell(reading: &[Reading], time_index: usize) -> Option<(u64, usize, String)> {
    let time = reading.get(time_index)?;
    let empty = time
        .first_empty
        .map(|line| (line, format!("empty cell in column \"{TIME_COLUMN}\"")));
    let bad_time = [time.first_bad.clone(), empty]
        .into_iter()
        .flatten()
        .min_by_key(|(line, _)| *line);
    if let Some((line, message)) = bad_time {
        return Some((
            line,
            time_index + 1,
            format!("{message}: expected the sample time in seconds"),
        ));
    }
    reading
        .iter()
        .enumerate()
        .filter(|(_, c)| c.numbers > 0)
        .filter_map(|(k, c)| c.first_bad.as_ref().map(|(line, m)| (*line, k, m, c.numbers)))
        .min_by_key(|(line, k, _, _)| (*line, *k))
        .map(|(line, k, message, numbers)| {
            let plural = if numbers == 1 { "" } else { "s" };
            (
                line,
                k + 1,
                format!("{message} (the column holds {numbers} number{plural}, so every cell must be one)"),
            )
        })
}

impl Reading {
    /// An empty column named `name`.
    fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            values: Vec::new(),
            numbers: 0,
            first_bad: None,
            first_empty: None,
        }
    }

    /// Read one cell of file line `line`: its value, NaN when it is empty or not a finite
    /// number (remembering the first such cell).
    fn push(&mut self, cell: &str, line: u64) {
        let value = match cell.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                self.numbers += 1;
                v
            }
            Ok(_) => {
                self.numbers += 1;
                self.note(
                    line,
                    format!("\"{cell}\" in column \"{}\" is not a finite number", self.name),
                );
                f64::NAN
            }
            Err(_) if cell.is_empty() => {
                self.first_empty.get_or_insert(line);
                f64::NAN
            }
            Err(_) => {
                self.note(line, format!("\"{cell}\" in column \"{}\" is not a number", self.name));
                f64::NAN
            }
        };
        self.values.push(value);
    }

    /// Remember the first bad cell of the column.
    fn note(&mut self, line: u64, message: String) {
        if self.first_bad.is_none() {
            self.first_bad = Some((line, message));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error of parsing `text` as `log.csv`, as displayed.
    fn fails(text: &str) -> String {
        TimeSeries::parse(text, "log.csv").unwrap_err().to_string()
    }

    #[test]
    fn units_come_from_the_suffix_compound_ones_first() {
        assert_eq!(unit_of("knee_r_pressure_kPa"), "kPa");
        assert_eq!(unit_of("hip_r_rate_rad_s"), "rad/s");
        assert_eq!(unit_of("hip_r_acceleration_rad_s2"), "rad/s²");
        assert_eq!(unit_of("hip_r_torque_N_m"), "N·m");
        assert_eq!(unit_of("torso_z_m"), "m");
        assert_eq!(unit_of("knee_r_volume_cm3"), "cm³");
        assert_eq!(unit_of("valve_knee_r"), "");
        assert_eq!(unit_of("kPa"), "");
        assert_eq!(quantity_of("knee_r_pressure_kPa"), "knee_r_pressure");
        assert_eq!(quantity_of("hip_r_rate_rad_s"), "hip_r_rate");
        assert_eq!(quantity_of("valve_knee_r"), "valve_knee_r");
    }

    #[test]
    fn a_pressure_log_reads_with_its_text_and_valve_columns() {
        let text = "# valve controller log\ntime_s,knee_r_pressure_kPa,valve_knee_r,phase\n\
                    0,0.5,1,start\n0.001,2.5,1,start\n\n0.002,4,-1,done\n";
        let s = TimeSeries::parse(text, "log.csv").unwrap();
        assert_eq!(s.time, [0.0, 0.001, 0.002]);
        let gap = TimeSeries::parse("time_s,p_kPa,none\n0,1,\n1,,\n2,3,\n", "gap.csv").unwrap();
        let p = &gap.column("p_kPa").unwrap().values;
        assert!(
            p[0] == 1.0 && p[1].is_nan() && p[2] == 3.0,
            "an empty cell is no value: {p:?}"
        );
        assert_eq!(gap.text_columns, ["none"], "a column of empty cells holds no number");
        assert_eq!(s.lines, [3, 4, 6]);
        assert_eq!(s.columns.len(), 2);
        assert_eq!(s.column("valve_knee_r").unwrap().values, [1.0, 1.0, -1.0]);
        assert_eq!(s.text_columns, ["phase"]);
        assert_eq!(s.sample_interval(), 0.001);
        assert_eq!(s.duration(), 0.002);
    }

    #[test]
    fn every_bad_input_names_the_file_line_and_column() {
        let e = fails("t_s,p_kPa\n0,1\n1,2\n");
        assert!(
            e.starts_with("log.csv:1: missing column \"time_s\"") && e.contains("t_s, p_kPa"),
            "{e}"
        );
        let e = fails("time_s,p_kPa\n0,1\n0.002,2\n0.001,3\n");
        assert!(
            e.starts_with("log.csv:4:1: time_s 0.001 is not after 0.002 (line 3)"),
            "{e}"
        );
        let e = fails("p_kPa,time_s\n1,0\n2,0\n");
        assert!(e.starts_with("log.csv:3:2: time_s 0 is not after 0"), "{e}");
        let e = fails("time_s,p_kPa\n0,1\nNaN,2\n");
        assert!(
            e.starts_with("log.csv:3:1: \"NaN\" in column \"time_s\" is not a finite number") && e.contains("seconds"),
            "{e}"
        );
        let e = fails("time_s,p_kPa,q_kPa\n0,1,1\n1,2,abc\n2,x,3\n");
        assert!(
            e.starts_with("log.csv:3:3: \"abc\" in column \"q_kPa\" is not a number") && e.contains("holds 2 numbers"),
            "{e}"
        );
        let e = fails("# log\ntime_s,p_kPa\n\n0,1\n# pause\n\n1,x\n");
        assert!(e.starts_with("log.csv:7:2: \"x\" in column \"p_kPa\""), "{e}");
        let e = fails("time_s,p_kPa\n0,1\n,2\n");
        assert!(
            e.starts_with("log.csv:3:1: empty cell in column \"time_s\": expected the sample time"),
            "{e}"
        );
        let e = fails("time_s,p_kPa\n0,1\n1,inf\n");
        assert!(e.starts_with("log.csv:3:2: \"inf\""), "{e}");
        let e = fails("time_s,p_kPa\n0,1\n");
        assert!(e.starts_with("log.csv:2: only one data row"), "{e}");
        let e = fails("time_s,p_kPa\n");
        assert!(e.starts_with("log.csv: no data rows"), "{e}");
        let e = fails("");
        assert!(e.starts_with("log.csv: empty file"), "{e}");
        let e = fails("time_s,p_kPa\n0,1\n1,2,3\n");
        assert!(e.starts_with("log.csv:3:3: 3 fields, expected 2"), "{e}");
        let e = fails("time_s,p_kPa,p_kPa\n0,1,1\n1,2,2\n");
        assert!(e.starts_with("log.csv:1:3: column \"p_kPa\" repeats column 2"), "{e}");
        let e = fails("time_s,,p_kPa\n0,1,1\n1,2,2\n");
        assert!(e.starts_with("log.csv:1:2: empty column name"), "{e}");
    }

    #[test]
    fn a_series_built_in_memory_is_checked_alike() {
        let col = |v: Vec<f64>| Column {
            name: "p_kPa".into(),
            values: v,
        };
        assert!(TimeSeries::new("m", vec![0.0, 1.0], vec![col(vec![1.0, 2.0])]).is_ok());
        let e = TimeSeries::new("m", vec![0.0, 1.0, 1.0], vec![])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m: time_s 1 (row 3) is not after 1 (row 2)"), "{e}");
        let e = TimeSeries::new("m", vec![0.0], vec![]).unwrap_err().to_string();
        assert!(e.contains("1 samples: expected at least 2"), "{e}");
        let e = TimeSeries::new("m", vec![0.0, 1.0], vec![col(vec![1.0])])
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 values for 2 times"), "{e}");
        let e = TimeSeries::new("m", vec![0.0, 1.0], vec![col(vec![1.0, f64::INFINITY])])
            .unwrap_err()
            .to_string();
        assert!(e.contains("inf in column \"p_kPa\" (row 2)"), "{e}");
        assert!(TimeSeries::new("m", vec![0.0, 1.0], vec![col(vec![1.0, f64::NAN])]).is_ok());
    }

    /// A CSV-like file: a header from a few names (`time_s` among them), then rows of cells
    /// from numbers, non-finite and bad values, blank and comment lines, ragged or not.
    fn csv_like() -> impl proptest::strategy::Strategy<Value = String> {
        use proptest::prelude::*;
        let name = prop::sample::select(vec!["time_s", "p_kPa", "q_rad", "phase", "", "time_s"]);
        let cell = prop::sample::select(vec![
            "0", "1", "-1", "0.5", "1e3", "2", "nan", "inf", "abc", "", "\"3\"", " 4 ",
        ]);
        let row = prop::collection::vec(cell, 0..5).prop_map(|c| c.join(","));
        let extra = prop::sample::select(vec!["", "# note", "\r"]);
        (
            prop::collection::vec(name, 0..5),
            prop::collection::vec((row, extra), 0..8),
        )
            .prop_map(|(h, rows)| {
                let mut text = h.join(",");
                for (r, e) in rows {
                    text.push('\n');
                    text.push_str(&r);
                    text.push_str(e);
                }
                text
            })
    }

    proptest::proptest! {
        #[test]
        fn any_text_is_a_valid_series_or_an_error_naming_the_file(text in csv_like()) {
            match TimeSeries::parse(&text, "f.csv") {
                Ok(s) => {
                    proptest::prop_assert!(s.time.len() >= 2);
                    proptest::prop_assert!(s.time.windows(2).all(|w| w[1] > w[0]));
                    proptest::prop_assert!(s.columns.iter().all(|c| c.values.len() == s.time.len()));
                    proptest::prop_assert!(s.columns.iter().all(|c| c.values.iter().all(|v| !v.is_infinite())));
                    let c = super::super::compare(&s, &s, &super::super::Settings::default());
                    if let Ok(c) = c {
                        proptest::prop_assert_eq!(c.fit.offset, 0.0);
                    }
                }
                Err(e) => proptest::prop_assert!(e.to_string().starts_with("f.csv"), "{}", e),
            }
        }

        #[test]
        fn arbitrary_text_never_panics(text in "(?s).{0,120}") {
            let _ = TimeSeries::parse(&text, "f.csv");
        }
    }
}
