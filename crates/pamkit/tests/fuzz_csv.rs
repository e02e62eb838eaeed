//! Fuzz tests of the CSV readers: `DataTable::parse` (every bench-data file: blocked force,
//! volume, sensor characterisation, arm logs), the column look-ups the `pamkit calib`
//! commands make with the fits they feed (`fit_surface`, `fit_curve`), and the arm-log reader
//! `ArmLog::from_table` with `estimate_arm`. Valid samples are the virtual bench's datasets
//! (first rows of each); edits change headers (names, units), cells, row lengths, rows and
//! columns, plus raw edits.

mod fuzz_common;

use fuzz_common::*;
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::calibration::MuscleCalibration;
use pamkit::calib::estimate::{ArmLog, EstimateOptions, Smoothing, estimate_arm, muscle_order};
use pamkit::calib::fit::{fit_curve, fit_surface};
use pamkit::calib::polynomial::{Polynomial2, Terms};
use pamkit::calib::table::{DataTable, TableError};
use pamkit::units::Dimension;
use proptest::prelude::*;
use proptest::sample::select;
use std::sync::OnceLock;

/// Rows kept of each bench dataset (enough for fits and a baseline window, fast to parse).
const ROWS: usize = 14;

/// Every virtual-bench dataset as a short CSV text (made once).
fn samples() -> &'static [String] {
    static S: OnceLock<Vec<String>> = OnceLock::new();
    S.get_or_init(|| {
        pamkit::calib::bench::synthesize_all(7)
            .iter()
            .map(|d| {
                let mut s = format!("# {}\n", d.file_stem);
                let header: Vec<&str> = d.columns.iter().map(|c| c.header.as_str()).collect();
                s.push_str(&header.join(","));
                s.push('\n');
                for i in 0..d.rows().min(ROWS) {
                    let row: Vec<String> = d.columns.iter().map(|c| format!("{}", c.values[i])).collect();
                    s.push_str(&row.join(", "));
                    s.push('\n');
                }
                s
            })
            .collect()
    })
}

/// One structure-aware edit of a CSV grid; `usize`s pick rows and columns modulo their count.
#[derive(Debug, Clone)]
enum CsvOp {
    Header(usize, String),
    Cell(usize, usize, String),
    DropColumn(usize),
    DuplicateColumn(usize),
    DropRow(usize),
    DuplicateRow(usize),
    CutRow(usize, usize),
    ExtendRow(usize, String),
    InsertLine(usize, String),
}

fn apply(grid: &mut Vec<Vec<String>>, ops: &[CsvOp]) {
    for op in ops {
        let rows = grid.len();
        if rows == 0 {
            return;
        }
        let width = grid[0].len().max(1);
        let data = |r: usize| if rows > 1 { 1 + r % (rows - 1) } else { 0 };
        match op {
            CsvOp::Header(c, h) => {
                if !grid[0].is_empty() {
                    grid[0][c % width] = h.clone();
                }
            }
            CsvOp::Cell(r, c, v) => {
                let row = &mut grid[data(*r)];
                if !row.is_empty() {
                    let n = row.len();
                    row[c % n] = v.clone();
                }
            }
            CsvOp::DropColumn(c) => {
                for row in grid.iter_mut() {
                    if c % width < row.len() {
                        row.remove(c % width);
                    }
                }
            }
            CsvOp::DuplicateColumn(c) => {
                for row in grid.iter_mut() {
                    if let Some(x) = row.get(c % width).cloned() {
                        row.insert(c % width, x);
                    }
                }
            }
            CsvOp::DropRow(r) => {
                grid.remove(r % rows);
            }
            CsvOp::DuplicateRow(r) => {
                let x = grid[data(*r)].clone();
                grid.insert(data(*r), x);
            }
            CsvOp::CutRow(r, n) => {
                let row = &mut grid[r % rows];
                let keep = n % (row.len() + 1);
                row.truncate(keep);
            }
            CsvOp::ExtendRow(r, v) => grid[r % rows].push(v.clone()),
            CsvOp::InsertLine(r, line) => grid.insert(r % (rows + 1), vec![line.clone()]),
        }
    }
}

fn grid_of(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// Headers for edits: every quantity name of the samples with every unit spelling (right and
/// wrong), plus malformed headers.
fn header_text() -> impl Strategy<Value = String> + Clone {
    let mut names: Vec<String> = Vec::new();
    for s in samples() {
        for h in grid_of(s)[0].iter() {
            let n = h.rsplit_once('_').map_or(h.as_str(), |(n, _)| n).to_string();
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    let units: Vec<String> = unit_spellings().into_iter().filter(|u| !u.contains(' ')).collect();
    prop_oneof![
        6 => (select(names), select(units)).prop_map(|(n, u)| if u.is_empty() { n } else { format!("{n}_{u}") }),
        1 => select(vec!["", "_", "_kPa", "force_", "a_b_c", "force_N_N", "\"force_N\"", "# x", "trial", "time"])
            .prop_map(str::to_string),
        1 => "[a-z_]{0,10}",
    ]
}

fn cell_text() -> impl Strategy<Value = String> + Clone {
    prop_oneof![
        6 => number_text(),
        1 => select(vec!["", " ", "\"1\"", "\"1,5\"", "1;2", "#", "abc", "\"", "1 2", "true"]).prop_map(str::to_string),
    ]
}

/// Structure-aware edits of one of the samples.
fn csv_mutations() -> impl Strategy<Value = String> {
    let n = samples().len();
    let op = prop_oneof![
        3 => (any::<usize>(), header_text()).prop_map(|(c, h)| CsvOp::Header(c, h)),
        5 => (any::<usize>(), any::<usize>(), cell_text()).prop_map(|(r, c, v)| CsvOp::Cell(r, c, v)),
        1 => any::<usize>().prop_map(CsvOp::DropColumn),
        1 => any::<usize>().prop_map(CsvOp::DuplicateColumn),
        1 => any::<usize>().prop_map(CsvOp::DropRow),
        1 => any::<usize>().prop_map(CsvOp::DuplicateRow),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(r, k)| CsvOp::CutRow(r, k)),
        1 => (any::<usize>(), cell_text()).prop_map(|(r, v)| CsvOp::ExtendRow(r, v)),
        1 => (any::<usize>(), select(vec!["# comment", "", "   ", ",,,", "\"", "#", "a,\"b"]))
            .prop_map(|(r, l)| CsvOp::InsertLine(r, l.to_string())),
    ];
    (0..n, proptest::collection::vec(op, 1..=4)).prop_map(|(k, ops)| {
        let mut grid = grid_of(&samples()[k]);
        apply(&mut grid, &ops);
        let lines: Vec<String> = grid.iter().map(|r| r.join(",")).collect();
        lines.join("\n") + "\n"
    })
}

/// Raw edits of one of the samples, or arbitrary bytes.
fn csv_raw() -> impl Strategy<Value = Vec<u8>> {
    let tokens = &[
        ",", "\n", "\r\n", "\"", "#", "_kPa", "_", "nan", "1e400", "-", "\r", ";",
    ];
    let all: Vec<BoxedStrategy<Vec<u8>>> = samples().iter().map(|s| raw_mutations(s, tokens).boxed()).collect();
    proptest::strategy::Union::new(all)
}

const NAME: &str = "fuzz/bench.csv";

/// A four-muscle calibration for the arm logs (simple, well-conditioned surfaces).
fn calibrations(arm: &Arm2Dof) -> Vec<MuscleCalibration> {
    muscle_order(arm)
        .iter()
        .map(|m| MuscleCalibration {
            name: m.to_string(),
            contraction: Polynomial2 {
                terms: vec![(0, 0, 0.01), (1, 0, 0.004), (0, 1, -0.001)],
            },
            force: Polynomial2 {
                terms: vec![(0, 0, 5.0), (1, 0, 2.0), (0, 1, 20.0)],
            },
        })
        .collect()
}

fn check_table_error(text: &str, e: &TableError) {
    let shown = message(e);
    assert!(shown.contains(NAME), "error does not name the file: {shown}");
    if e.column.is_some() {
        assert!(e.line.is_some(), "a column without a line: {shown}");
    }
    if let Some(l) = e.line {
        let lines = text.split('\n').count() as u64;
        assert!(l >= 1 && l <= lines + 1, "line {l} of a {lines}-line text: {shown}");
    } else {
        assert!(
            ["column", "header", "empty file", "no data rows"]
                .iter()
                .any(|w| shown.contains(w)),
            "a whole-file error that names no column: {shown}"
        );
    }
}

/// The CSV properties: no panic; errors name the file and a line or column; an accepted
/// table holds finite SI values in equal-length columns; the look-ups, fits and the arm-log
/// estimation that the commands run on it give finite results or errors naming the file.
fn check(text: &str) {
    let t = match DataTable::parse(text, NAME) {
        Err(e) => return check_table_error(text, &e),
        Ok(t) => t,
    };
    assert!(t.rows() > 0);
    for c in &t.columns {
        assert_eq!(c.values.len(), t.rows(), "column {} has another length", c.header);
    }
    assert_finite("table", &t.columns);
    let lookup = |name: &str, dim: Dimension| match t.values(name, dim) {
        Ok(v) => Some(v.to_vec()),
        Err(e) => {
            check_table_error(text, &e);
            None
        }
    };
    // `pamkit calib fit-force` / `fit-volume` / `fit-sensor`.
    if let (Some(c), Ok(p), Some(f)) = (
        lookup("contraction", Dimension::Length),
        t.gauge("pressure"),
        lookup("force", Dimension::Force),
    ) && let Ok(fit) = fit_surface(&c, &p, &f, &Terms::eq_4_17())
    {
        assert_finite("force surface", &fit.polynomial);
    }
    if let (Some(c), Some(v)) = (
        lookup("contraction", Dimension::Length),
        lookup("volume", Dimension::Volume),
    ) && let Ok(fit) = fit_curve(&c, &v, 3)
    {
        assert_finite("volume curve", &fit.polynomial);
    }
    if let (Some(l), Some(p), Some(c)) = (
        lookup("length_sensor", Dimension::Voltage),
        lookup("pressure_sensor", Dimension::Voltage),
        lookup("contraction", Dimension::Length),
    ) && let Ok(fit) = fit_surface(&l, &p, &c, &Terms::per_dimension(3, 3))
    {
        assert_finite("sensor surface", &fit.polynomial);
    }
    // `pamkit estimate arm`.
    let arm = Arm2Dof::thesis();
    match ArmLog::from_table(&t, &arm) {
        Err(e) => check_table_error(text, &e),
        Ok(log) => {
            assert_eq!(log.len(), t.rows());
            let opt = EstimateOptions {
                baseline: 0.03,
                smoothing: Smoothing::MovingAverage(2),
                baseline_forces: true,
            };
            if let Ok(est) = estimate_arm(&arm, &calibrations(&arm), &log, &opt) {
                assert_eq!(est.angles.len(), log.len());
            }
        }
    }
}

#[test]
fn the_samples_load_and_the_edits_change_them() {
    assert!(
        samples().len() >= 8,
        "the bench has blocked-force, volume, sensor and arm datasets"
    );
    for s in samples() {
        let t = DataTable::parse(s, NAME).unwrap_or_else(|e| panic!("a bench sample loads: {e}\n{s}"));
        assert_eq!(t.rows(), ROWS.min(t.rows()));
        check(s);
        let mut g = grid_of(s);
        let before = g.clone();
        apply(&mut g, &[CsvOp::Header(0, "x_furlong".into())]);
        assert_ne!(g, before);
        let e = DataTable::parse(&(g.iter().map(|r| r.join(",")).collect::<Vec<_>>().join("\n")), NAME).unwrap_err();
        assert_eq!((e.line, e.column), (Some(1), Some(1)), "{e}");
    }
    assert!(
        samples().iter().any(|s| {
            let t = DataTable::parse(s, NAME).unwrap();
            ArmLog::from_table(&t, &Arm2Dof::thesis()).is_ok()
        }),
        "some samples are arm logs"
    );
}

#[test]
fn csv_structured() {
    fuzz("csv_structured", csv_mutations(), 0.005, 0.05, |text| {
        check(text);
        DataTable::parse(text, NAME).is_ok()
    });
}

#[test]
fn csv_raw_edits() {
    fuzz("csv_raw_edits", csv_raw(), 0.005, 0.05, |bytes| {
        check(&lossy(bytes));
        DataTable::parse(&lossy(bytes), NAME).is_ok()
    });
}
