//! Bench-data tables: CSV files whose headers carry units (`pressure_kPa, contraction_mm,
//! force_N`), read once into SI columns so fits and estimators never see a unit again.
//!
//! A header is `name_unit`: the text after the last underscore must be a unit the
//! [`crate::units`] module knows ("kPa", "mm", "cm3", "V", "deg", "N·m" …). A header with no
//! underscore ("trial", "cycle", "point") is a dimensionless count. Pressures in plain "kPa",
//! "psi" … are gauge and become absolute Pa, as everywhere in pamkit; [`DataTable::gauge`]
//! gives them back as gauge. Lines starting with `#` are comments.

use crate::units::{ATMOSPHERIC_PRESSURE, Dimension, UnitConversion, unit_conversion};

/// Why a data file could not be read, with its name and (where known) line and column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}{}: {message}", location(*.line, *.column))]
pub struct TableError {
    /// The file (or other source) name.
    pub source_name: String,
    /// 1-based line, if the problem is on one line.
    pub line: Option<u64>,
    /// 1-based column, if the problem is in one field.
    pub column: Option<usize>,
    /// What is wrong and what was expected.
    pub message: String,
}

fn location(line: Option<u64>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

/// One column: its quantity name, unit and values in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct TableColumn {
    /// The header as written, e.g. `pressure_kPa`.
    pub header: String,
    /// The quantity name, e.g. `pressure`.
    pub name: String,
    /// The unit as written (empty for a dimensionless count).
    pub unit: String,
    /// How the unit converts to SI (`None` for a dimensionless count).
    pub conversion: Option<UnitConversion>,
    /// Values in SI (pressures absolute Pa).
    pub values: Vec<f64>,
}

impl TableColumn {
    /// The dimension of the column ([`Dimension::Dimensionless`] for counts).
    pub fn dimension(&self) -> Dimension {
        self.conversion.map_or(Dimension::Dimensionless, |c| c.dimension)
    }
}

/// A parsed data file: named SI columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    /// The file name used in messages.
    pub source_name: String,
    /// Columns in file order.
    pub columns: Vec<TableColumn>,
    /// The file line of every row (1-based), for messages about a row.
    pub lines: Vec<u64>,
}

impl DataTable {
    /// Parse CSV text; `source_name` names the file in every error.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, TableError> {
        let err = |line: Option<u64>, column: Option<usize>, message: String| TableError {
            source_name: source_name.to_string(),
            line,
            column,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let lines_of = LineIndex::new(text);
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
        if headers.is_empty() || headers.iter().all(str::is_empty) {
            return Err(err(
                None,
                None,
                "empty file: expected a header line such as \"pressure_kPa,contraction_mm,force_N\"".into(),
            ));
        }
        let mut columns = Vec::with_capacity(headers.len());
        for (k, h) in headers.iter().enumerate() {
            let col = parse_header(h).map_err(|m| err(Some(header_line), Some(k + 1), m))?;
            if columns.iter().any(|c: &TableColumn| c.name == col.name) {
                return Err(err(
                    Some(header_line),
                    Some(k + 1),
                    format!("column \"{h}\" repeats the quantity \"{}\"", col.name),
                ));
            }
            columns.push(col);
        }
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
            if record.len() != columns.len() {
                let col = record.len().min(columns.len()) + 1;
                return Err(err(
                    Some(line),
                    Some(col),
                    format!(
                        "{} fields, expected {} (one per header column)",
                        record.len(),
                        columns.len()
                    ),
                ));
            }
            for (k, field) in record.iter().enumerate() {
                let c = &mut columns[k];
                let value: f64 = field.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                    let what = if field.is_empty() {
                        "empty field".to_string()
                    } else {
                        format!("\"{field}\"")
                    };
                    err(
                        Some(line),
                        Some(k + 1),
                        format!("{what} in column \"{}\" is not a finite number", c.header),
                    )
                })?;
                let si = c.conversion.map_or(value, |u| u.to_si(value));
                if !si.is_finite() {
                    return Err(err(
                        Some(line),
                        Some(k + 1),
                        format!("\"{field}\" in column \"{}\" overflows to {si} in SI units", c.header),
                    ));
                }
                c.values.push(si);
            }
            lines.push(line);
        }
        if lines.is_empty() {
            return Err(err(None, None, "no data rows after the header".into()));
        }
        Ok(Self {
            source_name: source_name.to_string(),
            columns,
            lines,
        })
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// The column named `name`, which must have dimension `dim`; the error lists what the file has.
    pub fn column(&self, name: &str, dim: Dimension) -> Result<&TableColumn, TableError> {
        let found = self.columns.iter().find(|c| c.name == name);
        match found {
            Some(c) if c.dimension() == dim => Ok(c),
            Some(c) => Err(self.error(format!(
                "column \"{}\" is {}, expected {} (units: {})",
                c.header,
                describe(c.dimension()),
                describe(dim),
                dim.known_units().join(", ")
            ))),
            None => Err(self.error(format!(
                "missing column \"{name}_<unit>\" ({}; e.g. {name}_{}); the file has: {}",
                describe(dim),
                dim.known_units().first().copied().unwrap_or("1"),
                self.headers().join(", ")
            ))),
        }
    }

    /// The values of column `name` (SI), checked to have dimension `dim`.
    pub fn values(&self, name: &str, dim: Dimension) -> Result<&[f64], TableError> {
        Ok(&self.column(name, dim)?.values)
    }

    /// The values of column `name` (SI), each inside the plausible range of `q`
    /// ([`crate::plausibility`]); the error names the file, the line and the column.
    pub fn plausible(
        &self,
        name: &str,
        dim: Dimension,
        q: crate::plausibility::Quantity,
    ) -> Result<&[f64], TableError> {
        let col = self.column(name, dim)?;
        for (row, &v) in col.values.iter().enumerate() {
            if let Err(m) = crate::plausibility::check(q, v) {
                return Err(self.row_error(row, format!("{}: {m}", col.header)));
            }
        }
        Ok(&col.values)
    }

    /// A pressure column as **gauge** Pa (the file's plain "kPa" values, in Pa).
    pub fn gauge(&self, name: &str) -> Result<Vec<f64>, TableError> {
        Ok(self
            .values(name, Dimension::Pressure)?
            .iter()
            .map(|p| p - ATMOSPHERIC_PRESSURE)
            .collect())
    }

    /// Whether a column named `name` exists.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c.name == name)
    }

    /// The headers as written.
    pub fn headers(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.header.as_str()).collect()
    }

    /// An error about the whole file.
    pub fn error(&self, message: String) -> TableError {
        TableError {
            source_name: self.source_name.clone(),
            line: None,
            column: None,
            message,
        }
    }

    /// An error about data row `row` (0-based), reported at its file line.
    pub fn row_error(&self, row: usize, message: String) -> TableError {
        TableError {
            source_name: self.source_name.clone(),
            line: self.lines.get(row).copied(),
            column: None,
            message,
        }
    }
}

fn describe(d: Dimension) -> String {
    match d {
        Dimension::Dimensionless => "a dimensionless count".into(),
        d => format!("a {} (SI unit {})", d.name(), d.si_unit()),
    }
}

/// `pressure_kPa` → name "pressure", unit "kPa"; `trial` → a dimensionless count.
fn parse_header(h: &str) -> Result<TableColumn, String> {
    if h.is_empty() {
        return Err("empty column header: expected name_unit, e.g. force_N".into());
    }
    let (name, unit) = match h.rsplit_once('_') {
        Some((n, u)) if !n.is_empty() => (n, u),
        Some(_) => return Err(format!("header \"{h}\" has no quantity name before the unit")),
        None => (h, ""),
    };
    let conversion = if unit.is_empty() {
        if h.ends_with('_') {
            return Err(format!("header \"{h}\" ends in \"_\" but names no unit"));
        }
        None
    } else {
        Some(unit_conversion(unit).ok_or_else(|| {
            format!(
                "unknown unit \"{unit}\" in header \"{h}\": expected name_unit with a unit such as kPa, psi, mm, cm, N, V, cm3, deg, s (a column without a unit must have no underscore)"
            )
        })?)
    };
    Ok(TableColumn {
        header: h.to_string(),
        name: name.to_string(),
        unit: unit.to_string(),
        conversion,
        values: Vec::new(),
    })
}

/// The 1-based line of every byte of a text, for messages.
pub(crate) struct LineIndex<'a> {
    /// The text.
    text: &'a str,
    /// The byte offset of every newline.
    newlines: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// The index of `text`.
    pub(crate) fn new(text: &'a str) -> Self {
        Self {
            text,
            newlines: text.match_indices('\n').map(|(i, _)| i).collect(),
        }
    }

    /// The line of the record at `p`. The csv crate positions a record where it began reading
    /// it, before any comment or blank lines it skipped: the record's own line is the first
    /// other line from there.
    pub(crate) fn line(&self, p: &csv::Position) -> u64 {
        let mut b = usize::try_from(p.byte()).unwrap_or(self.text.len());
        while let Some(rest) = self.text.get(b..).filter(|r| !r.is_empty()) {
            let end = rest.find('\n').map_or(rest.len(), |i| i + 1);
            let line = &rest[..end];
            if !(line.starts_with('#') || line.trim_end_matches(['\r', '\n']).is_empty()) {
                break;
            }
            b += end;
        }
        self.newlines.partition_point(|&n| n < b) as u64 + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn units_in_headers_become_si_and_gauge_is_explicit() {
        let t = DataTable::parse(
            "# blocked force\npressure_kPa, contraction_mm, force_N, trial\n5, 2.5, 10, 1\n55,0,120,1\n",
            "bf.csv",
        )
        .unwrap();
        assert_eq!(t.rows(), 2);
        assert_relative_eq!(t.values("contraction", Dimension::Length).unwrap()[0], 2.5e-3);
        assert_relative_eq!(
            t.values("pressure", Dimension::Pressure).unwrap()[1],
            55e3 + ATMOSPHERIC_PRESSURE
        );
        assert_relative_eq!(t.gauge("pressure").unwrap()[1], 55e3, max_relative = 1e-12);
        assert_eq!(t.values("trial", Dimension::Dimensionless).unwrap(), &[1.0, 1.0]);
        assert_eq!(t.lines, vec![3, 4]);
    }

    #[test]
    fn psi_and_cm3_convert() {
        let t = DataTable::parse("p_psia,v_cm3\n14.7,42.43\n", "x.csv").unwrap();
        assert_relative_eq!(
            t.values("p", Dimension::Pressure).unwrap()[0],
            14.7 * 6894.757293168,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            t.values("v", Dimension::Volume).unwrap()[0],
            42.43e-6,
            max_relative = 1e-12
        );
    }

    #[test]
    fn non_number_names_line_and_column() {
        let e = DataTable::parse("pressure_kPa,force_N\n5,10\n10,abc\n", "bf.csv").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(2)));
        let s = e.to_string();
        assert!(
            s.starts_with("bf.csv:3:2:") && s.contains("\"abc\"") && s.contains("force_N"),
            "{s}"
        );
        let e = DataTable::parse("pressure_kPa,force_N\n5,nan\n", "bf.csv").unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(2)));
        // Found by the fuzz tests: a value finite in the file's unit but not in SI.
        let e = DataTable::parse("pressure_kPa,force_N\n1e308,1\n", "bf.csv").unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(1)), "{e}");
        assert!(e.to_string().contains("overflows"), "{e}");
        let e = DataTable::parse("pressure_kPa,force_N\n5,\n", "bf.csv").unwrap_err();
        assert!(e.to_string().contains("empty field"), "{e}");
        // A blank or comment line before the bad cell: the cell's own line, not the first
        // skipped one (the csv crate positions a record where it began reading).
        let e = DataTable::parse(
            "# bench log\npressure_kPa,force_N\n5,10\n\n# re-zeroed\n10,abc\n",
            "bf.csv",
        )
        .unwrap_err();
        assert_eq!((e.line, e.column), (Some(6), Some(2)), "{e}");
        let e = DataTable::parse("\n# header next\npressure_kPa,pressure_psi\n1,1\n", "bf.csv").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }

    #[test]
    fn short_row_names_the_first_missing_column() {
        let e = DataTable::parse("a_N,b_N,c_N\n1,2,3\n1,2\n", "f.csv").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(3)));
        assert!(e.to_string().contains("2 fields, expected 3"), "{e}");
    }

    #[test]
    fn unknown_unit_names_the_header_column() {
        let e = DataTable::parse("pressure_kPaa,force_N\n1,2\n", "f.csv").unwrap_err();
        assert_eq!((e.line, e.column), (Some(1), Some(1)));
        assert!(e.to_string().contains("\"kPaa\""), "{e}");
    }

    #[test]
    fn missing_and_wrong_dimension_columns_are_explained() {
        let t = DataTable::parse("pressure_kPa,force_mm\n1,2\n", "f.csv").unwrap();
        let e = t.column("contraction", Dimension::Length).unwrap_err().to_string();
        assert!(
            e.contains("missing column \"contraction_<unit>\"") && e.contains("pressure_kPa, force_mm"),
            "{e}"
        );
        let e = t.column("force", Dimension::Force).unwrap_err().to_string();
        assert!(e.contains("force_mm") && e.contains("expected a force"), "{e}");
    }

    #[test]
    fn empty_inputs_are_errors_not_panics() {
        assert!(DataTable::parse("", "e.csv").is_err());
        assert!(
            DataTable::parse("force_N\n", "e.csv")
                .unwrap_err()
                .to_string()
                .contains("no data rows")
        );
        assert!(
            DataTable::parse("force_N,force_kN\n1,2\n", "e.csv")
                .unwrap_err()
                .to_string()
                .contains("repeats")
        );
    }
}
