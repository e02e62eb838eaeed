//! Bounded Levenberg–Marquardt on the residuals of simulations, in scaled parameters, with a
//! central-difference Jacobian (each column two simulations).

use nalgebra::{DMatrix, DVector};

use super::residuals::Problem;

/// Relative step of the finite differences, in scaled parameters.
const FD_STEP: f64 = 1e-3;

/// The end of one minimisation.
pub(super) struct Run {
    pub x: Vec<f64>,
    pub iterations: usize,
}

/// The Jacobian of the residuals at `x` (rows: residuals; columns: parameters, per unit of
/// `scale`), by central differences clipped to the bounds.
pub(super) fn jacobian(
    problem: &mut Problem,
    x: &[f64],
    bounds: &[(f64, f64)],
    scale: &[f64],
) -> Result<DMatrix<f64>, String> {
    let m = problem.len();
    let mut j = DMatrix::zeros(m, x.len());
    let (mut plus, mut minus) = (Vec::with_capacity(m), Vec::with_capacity(m));
    let mut xp = x.to_vec();
    for k in 0..x.len() {
        let h = FD_STEP * scale[k];
        let hi = (x[k] + h).min(bounds[k].1);
        let lo = (x[k] - h).max(bounds[k].0);
        xp[k] = hi;
        problem.residuals(&xp, &mut plus)?;
        xp[k] = lo;
        problem.residuals(&xp, &mut minus)?;
        xp[k] = x[k];
        let d = (hi - lo) / scale[k];
        for i in 0..m {
            j[(i, k)] = (plus[i] - minus[i]) / d;
        }
    }
    Ok(j)
}

fn cost(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

/// Minimise ½‖r(x)‖² over the box `bounds`, from `x0`. `progress` hears each iteration and its
/// cost.
pub(super) fn minimise(
    problem: &mut Problem,
    x0: &[f64],
    bounds: &[(f64, f64)],
    scale: &[f64],
    max_iterations: usize,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<Run, String> {
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut r = Vec::new();
    problem.residuals(&x, &mut r)?;
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let mut trial = Vec::new();
    let mut iterations = 0;
    while iterations < max_iterations {
        iterations += 1;
        let j = jacobian(problem, &x, bounds, scale)?;
        let rv = DVector::from_column_slice(&r);
        let g = j.transpose() * &rv;
        let h = j.transpose() * &j;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = h.clone();
            for k in 0..n {
                a[(k, k)] += lambda * h[(k, k)].max(1e-12);
            }
            let Some(step) = a.cholesky().map(|ch| ch.solve(&(-&g))) else {
                lambda *= 10.0;
                continue;
            };
            let xn: Vec<f64> = (0..n)
                .map(|k| (x[k] + step[k] * scale[k]).clamp(bounds[k].0, bounds[k].1))
                .collect();
            problem.residuals(&xn, &mut trial)?;
            let cn = cost(&trial);
            if cn < c {
                let moved = (0..n).map(|k| ((xn[k] - x[k]) / scale[k]).abs()).fold(0.0, f64::max);
                let decrease = (c - cn) / c.max(1e-300);
                x = xn;
                std::mem::swap(&mut r, &mut trial);
                c = cn;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                progress(iterations, c);
                if decrease < 1e-10 || moved < 1e-9 {
                    return Ok(Run { x, iterations });
                }
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    Ok(Run { x, iterations })
}
