//! Whole-bench checks: determinism, shapes, sizes.

use super::*;

#[test]
fn datasets_have_their_contract_columns() {
    let all = synthesize_all(7);
    let stems: Vec<&str> = all.iter().map(|d| d.file_stem.as_str()).collect();
    println!("{stems:?}");
    for d in &all {
        let n = d.rows();
        assert!(n > 0, "{} is empty", d.file_stem);
        assert!(
            d.columns
                .iter()
                .all(|c| c.values.len() == n && c.values.iter().all(|v| v.is_finite()))
        );
        println!("{}: {} rows × {} columns", d.file_stem, n, d.columns.len());
    }
}

/// Least-squares polynomial surface z ≈ Σ a_ij xⁱ yʲ over `terms` (i, j), by SVD; returns
/// (RMSE, R²) of the fit on its own data.
fn surface_fit(x: &[f64], y: &[f64], z: &[f64], terms: &[(i32, i32)]) -> (f64, f64) {
    use nalgebra::{DMatrix, DVector};
    let n = z.len();
    let a = DMatrix::from_fn(n, terms.len(), |r, k| x[r].powi(terms[k].0) * y[r].powi(terms[k].1));
    let b = DVector::from_column_slice(z);
    let coef = a.clone().svd(true, true).solve(&b, 1e-12).expect("SVD with U and V");
    let resid = &a * coef - &b;
    let mean = z.iter().sum::<f64>() / n as f64;
    let ss_tot: f64 = z.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res = resid.norm_squared();
    ((ss_res / n as f64).sqrt(), 1.0 - ss_res / ss_tot)
}

fn full_cubic() -> Vec<(i32, i32)> {
    (0..=3).flat_map(|i| (0..=3).map(move |j| (i, j))).collect()
}

fn total_cubic() -> Vec<(i32, i32)> {
    full_cubic().into_iter().filter(|(i, j)| i + j <= 3).collect()
}

#[test]
fn calibration_fits_land_near_table_3_1() {
    let noise = Noise::thesis();
    let muscles = muscle::BenchMuscle::four();
    let sensors = sensor::SensorPair::four();
    for seed in [1u64, 2] {
        for k in 0..4 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(k as u64);
            let d = blocked_force::blocked_force(k, &muscles[k], &sensors[k], &noise, &mut rng);
            let col = |h: &str| d.column(h).unwrap().to_vec();
            let (vl, vp) = (col("length_sensor_V"), col("pressure_sensor_V"));
            let (c, f) = (col("contraction_mm"), col("force_N"));
            for (name, terms) in [("i,j<=3", full_cubic()), ("i+j<=3", total_cubic())] {
                let (lr, l2) = surface_fit(&vl, &vp, &c, &terms);
                let (fr, f2) = surface_fit(&vl, &vp, &f, &terms);
                println!(
                    "seed {seed} muscle {} {name}: length RMSE {lr:.3} mm R² {l2:.4}; force RMSE {fr:.2} N R² {f2:.4}",
                    k + 1
                );
                assert!(
                    (0.2..=0.7).contains(&lr),
                    "muscle {} {name}: length RMSE {lr} mm",
                    k + 1
                );
                assert!((1.5..=4.0).contains(&fr), "muscle {} {name}: force RMSE {fr} N", k + 1);
                assert!(l2 > 0.99 && f2 > 0.98);
            }
        }
    }
}

fn fit_coef(x: &[f64], y: &[f64], z: &[f64], terms: &[(i32, i32)]) -> Vec<f64> {
    use nalgebra::{DMatrix, DVector};
    let a = DMatrix::from_fn(z.len(), terms.len(), |r, k| {
        x[r].powi(terms[k].0) * y[r].powi(terms[k].1)
    });
    let coef = a.svd(true, true).solve(&DVector::from_column_slice(z), 1e-12).unwrap();
    coef.iter().copied().collect()
}

fn eval(coef: &[f64], terms: &[(i32, i32)], x: f64, y: f64) -> f64 {
    terms
        .iter()
        .zip(coef)
        .map(|((i, j), a)| a * x.powi(*i) * y.powi(*j))
        .sum()
}

/// Thesis-style estimates from an arm log with surfaces fitted to the blocked-force data:
/// (mean end-effector position error, m; mean per-axis end-effector force error in contact,
/// N, after a ±0.3-s moving average, thesis §3.2.2).
fn thesis_style_errors(d: &Dataset, lfit: &[Vec<f64>], ffit: &[Vec<f64>], terms: &[(i32, i32)]) -> (f64, f64) {
    let arm = arm();
    let nb = (BASELINE_WINDOW_S * SAMPLE_HZ) as usize;
    let col = |h: &str| d.column(h).unwrap().to_vec();
    let trial = col("trial");
    let v: Vec<[Vec<f64>; 2]> = (1..=4)
        .map(|m| [col(&format!("m{m}_length_V")), col(&format!("m{m}_pressure_V"))])
        .collect();
    let enc = [col("encoder1_deg"), col("encoder2_deg")];
    let (fx, fy) = (col("fx_N"), col("fy_N"));
    let c_est = |m: usize, i: usize| eval(&lfit[m], terms, v[m][0][i], v[m][1][i]) * 1e-3;
    let f_est = |m: usize, i: usize| eval(&ffit[m], terms, v[m][0][i], v[m][1][i]);
    let (mut pos, mut n_pos, mut force, mut n_force) = (0.0, 0usize, 0.0, 0usize);
    let mut start = 0;
    while start < trial.len() {
        let end = start + trial[start..].iter().take_while(|t| **t == trial[start]).count();
        let mean = |g: &dyn Fn(usize) -> f64| (start..start + nb).map(g).sum::<f64>() / nb as f64;
        let c0: Vec<f64> = (0..4).map(|m| mean(&|i| c_est(m, i))).collect();
        let f0: Vec<f64> = (0..4).map(|m| mean(&|i| f_est(m, i))).collect();
        let q0: Vec<f64> = (0..2).map(|j| mean(&|i| enc[j][i].to_radians())).collect();
        // Force baselined to the 7.5-N pre-tension (thesis §3.3.1), never negative.
        let tension = |m: usize, i: usize| (f_est(m, i) - f0[m] + 7.5).max(0.0);
        let w = 30;
        for i in start + nb..end {
            let qt = [enc[0][i].to_radians(), enc[1][i].to_radians()];
            let q = [0, 1].map(|j| {
                let c = [c_est(2 * j, i), c_est(2 * j + 1, i)];
                arm.joint_angle_from_contractions(j, c, [c0[2 * j], c0[2 * j + 1]], q0[j])
                    .unwrap()
            });
            let (a, b) = (arm.end_effector(q), arm.end_effector(qt));
            pos += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            n_pos += 1;
            let window = (i.saturating_sub(w)..=i + w).filter(|&k| k >= start && k < end);
            if i < start + w || i + w >= end || window.clone().any(|k| fx[k] == 0.0 && fy[k] == 0.0) {
                continue;
            }
            let avg = |g: &dyn Fn(usize) -> f64| window.clone().map(g).sum::<f64>() / (2 * w + 1) as f64;
            let tau = [0, 1].map(|j| avg(&|k| (tension(2 * j, k) - tension(2 * j + 1, k)) * arm.pulley_radius[j]));
            let fe = arm.end_effector_force(qt, tau).unwrap();
            force += ((fe[0] - avg(&|k| fx[k])).abs() + (fe[1] - avg(&|k| fy[k])).abs()) / 2.0;
            n_force += 1;
        }
        start = end;
    }
    (pos / n_pos.max(1) as f64, force / n_force.max(1) as f64)
}

#[test]
fn arm_estimates_land_in_the_thesis_range() {
    // Thesis Tables 3.2–3.3 and §3.2.1: mean position errors 1.0–1.3 cm, mean force errors
    // 0.06–0.24 N per axis (for forces of a few N). The bench's forces are larger (up to
    // ~20 N), so the force band is wider; both must stay centimetre / sub-newton.
    let all = synthesize_all(3);
    let terms = full_cubic();
    let (mut lfit, mut ffit) = (Vec::new(), Vec::new());
    for d in &all[..4] {
        let col = |h: &str| d.column(h).unwrap().to_vec();
        let (vl, vp) = (col("length_sensor_V"), col("pressure_sensor_V"));
        lfit.push(fit_coef(&vl, &vp, &col("contraction_mm"), &terms));
        ffit.push(fit_coef(&vl, &vp, &col("force_N"), &terms));
    }
    for d in all.iter().filter(|d| d.file_stem.starts_with("arm_")) {
        let (pos, force) = thesis_style_errors(d, &lfit, &ffit, &terms);
        println!(
            "{}: mean position error {:.2} cm, mean force error {force:.3} N",
            d.file_stem,
            pos * 100.0
        );
        if !d.file_stem.starts_with("arm_force_commanded") {
            // (With slack antagonists the muscle lengths no longer give the angle, §3.3.2.)
            assert!((0.003..0.03).contains(&pos), "{}: position error {pos} m", d.file_stem);
        }
        if d.file_stem.starts_with("arm_force") {
            assert!(force > 0.02 && force < 1.0, "{}: force error {force} N", d.file_stem);
        }
    }
}
