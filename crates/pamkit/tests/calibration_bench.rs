//! End to end on the virtual test bench with thesis-level noise: fit each muscle's sensor
//! surfaces (thesis §3.1.4), estimate the arm (§3.2) and check the error tables land in the
//! thesis' range (Tables 3.1–3.3: sub-millimetre/few-newton fits, centimetre-level position,
//! sub-newton force).

use pamkit::calib::bench::{Dataset, arm, synthesize_all};
use pamkit::calib::calibration::MuscleCalibration;
use pamkit::calib::estimate::{ArmLog, EstimateOptions, error_statistics, estimate_arm};
use pamkit::calib::fit::fit_surface;
use pamkit::calib::polynomial::Terms;
use pamkit::calib::table::DataTable;

/// A dataset through the CSV reader, as the CLI reads it (units in headers → SI).
fn table(d: &Dataset) -> DataTable {
    let mut text = d
        .columns
        .iter()
        .map(|c| c.header.as_str())
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for i in 0..d.rows() {
        let row: Vec<String> = d.columns.iter().map(|c| format!("{}", c.values[i])).collect();
        text.push_str(&row.join(","));
        text.push('\n');
    }
    DataTable::parse(&text, &d.file_stem).unwrap()
}

#[test]
fn virtual_bench_errors_fall_in_the_thesis_range() {
    let sets = synthesize_all(3);
    let find = |stem: &str| {
        sets.iter()
            .find(|d| d.file_stem == stem)
            .unwrap_or_else(|| panic!("{stem}"))
    };
    let terms = Terms::per_dimension(3, 3);
    let mut cals = Vec::new();
    for k in 1..=4 {
        let t = table(find(&format!("muscle{k}_blocked_force")));
        let (lv, pv) = (
            t.values("length_sensor", pamkit::units::Dimension::Voltage).unwrap(),
            t.values("pressure_sensor", pamkit::units::Dimension::Voltage).unwrap(),
        );
        let c = t.values("contraction", pamkit::units::Dimension::Length).unwrap();
        let f = t.values("force", pamkit::units::Dimension::Force).unwrap();
        let cf = fit_surface(lv, pv, c, &terms).unwrap();
        let ff = fit_surface(lv, pv, f, &terms).unwrap();
        // Table 3.1: length R² ≥ 0.997, RMSE 0.27–0.49 mm; force R² ≥ 0.989, RMSE 1.8–2.9 N.
        assert!(
            cf.quality.r_squared > 0.995 && (0.2e-3..0.7e-3).contains(&cf.quality.rmse),
            "{:?}",
            cf.quality
        );
        assert!(
            ff.quality.r_squared > 0.985 && (1.2..4.0).contains(&ff.quality.rmse),
            "{:?}",
            ff.quality
        );
        cals.push(MuscleCalibration {
            name: format!("m{k}"),
            contraction: cf.polynomial,
            force: ff.polynomial,
        });
    }
    let arm = arm();
    let opt = EstimateOptions::default();
    for stem in [
        "arm_ellipse_4cms",
        "arm_ellipse_8cms",
        "arm_ellipse_16cms",
        "arm_static_points",
    ] {
        let log = ArmLog::from_table(&table(find(stem)), &arm).unwrap();
        let e = error_statistics(&estimate_arm(&arm, &cals, &log, &opt).unwrap(), &log);
        let p = e.position.unwrap();
        // Table 3.2 / §3.2.1: average 1.0–1.3 cm, standard deviation 0.5–0.6 cm.
        assert!((0.003..0.025).contains(&p.mean) && p.std_dev < 0.02, "{stem}: {p:?}");
    }
    for stem in ["arm_force_commanded", "arm_force_fixed_antagonist"] {
        let log = ArmLog::from_table(&table(find(stem)), &arm).unwrap();
        let e = error_statistics(&estimate_arm(&arm, &cals, &log, &opt).unwrap(), &log);
        for j in 0..2 {
            // Table 3.3: average torque errors 0.02–0.04 N·m; sub-newton forces.
            let (t, f) = (e.torque[j].unwrap(), e.force[j].unwrap());
            assert!(t.mean < 0.1, "{stem} τ{}: {t:?}", j + 1);
            assert!(f.mean < 1.0, "{stem} f{}: {f:?}", j + 1);
        }
    }
}
