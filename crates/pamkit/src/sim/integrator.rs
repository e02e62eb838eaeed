//! Explicit Runge–Kutta steps on a flat state vector: classical RK4 (fixed step) and
//! Dormand–Prince 5(4) with an embedded error estimate (adaptive step).
//!
//! Both take a right-hand side `f(y, dy)`; the caller keeps the valve state fixed within
//! a step, so the right-hand side is smooth over every step taken.

/// Buffers for one step of either method (no allocation per step).
#[derive(Debug, Clone)]
pub struct StepBuffers {
    /// Stage derivatives k1…k7.
    pub k: [Vec<f64>; 7],
    /// Stage state.
    pub tmp: Vec<f64>,
    /// Error estimate of the last Dormand–Prince step.
    pub err: Vec<f64>,
}

impl StepBuffers {
    /// Buffers for states of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            err: vec![0.0; n],
        }
    }
}

/// One classical RK4 step of size `h` from `y` (with `k[0] = f(y)` already filled) into `out`.
pub fn rk4_step<E>(
    y: &[f64],
    h: f64,
    b: &mut StepBuffers,
    out: &mut [f64],
    f: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    let n = y.len();
    let [k1, k2, k3, k4, ..] = &mut b.k;
    for i in 0..n {
        b.tmp[i] = y[i] + 0.5 * h * k1[i];
    }
    f(&b.tmp, k2)?;
    for i in 0..n {
        b.tmp[i] = y[i] + 0.5 * h * k2[i];
    }
    f(&b.tmp, k3)?;
    for i in 0..n {
        b.tmp[i] = y[i] + h * k3[i];
    }
    f(&b.tmp, k4)?;
    for i in 0..n {
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Solving ODEs I, Table 5.2).
const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights minus the embedded 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// One Dormand–Prince step of size `h` from `y` (`k[0] = f(y)` filled) into `out`; leaves
/// `f(out)` in `k[6]` (first same as last) and the local error estimate in `b.err`.
pub fn dopri5_step<E2>(
    y: &[f64],
    h: f64,
    b: &mut StepBuffers,
    out: &mut [f64],
    f: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E2>,
) -> Result<(), E2> {
    let n = y.len();
    for s in 1..7 {
        let row = &A[s - 1];
        for i in 0..n {
            let mut acc = 0.0;
            for (j, a) in row.iter().enumerate().take(s) {
                acc += a * b.k[j][i];
            }
            b.tmp[i] = y[i] + h * acc;
        }
        if s == 6 {
            out.copy_from_slice(&b.tmp);
        }
        f(&b.tmp, &mut b.k[s])?;
    }
    for i in 0..n {
        let mut e = 0.0;
        for (j, w) in E.iter().enumerate() {
            e += w * b.k[j][i];
        }
        b.err[i] = h * e;
    }
    Ok(())
}

/// Weighted RMS norm of the error: `sqrt(mean((eᵢ / (atolᵢ + rtol·max(|y₀ᵢ|, |y₁ᵢ|)))²))`.
pub fn error_norm(err: &[f64], y0: &[f64], y1: &[f64], atol: &[f64], rtol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..err.len() {
        let sc = atol[i] + rtol * y0[i].abs().max(y1[i].abs());
        let r = err[i] / sc;
        s += r * r;
    }
    (s / err.len() as f64).sqrt()
}

// Dense output of Dormand–Prince 5(4), order 4 (Hairer, Nørsett & Wanner, Solving ODEs I,
// §II.6, the continuous extension of their code DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The state at fraction θ ∈ [0, 1] of the last [`dopri5_step`] (size `h`, from `y0` to `y1`,
/// its stages still in `b`), by the method's fourth-order continuous extension: no further
/// evaluation, and accurate to the step's own order where a cubic Hermite is only third.
pub fn dopri5_dense(y0: &[f64], y1: &[f64], b: &StepBuffers, h: f64, theta: f64, out: &mut [f64]) {
    let t = theta;
    let s = 1.0 - t;
    let k = &b.k;
    for i in 0..out.len() {
        let diff = y1[i] - y0[i];
        let bspl = h * k[0][i] - diff;
        let r4 = diff - h * k[6][i] - bspl;
        let r5 = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        out[i] = y0[i] + t * (diff + s * (bspl + t * (r4 + s * r5)));
    }
}

/// Cubic Hermite interpolation between (y0, f0) at 0 and (y1, f1) at h, at fraction θ ∈ [0, 1].
pub fn hermite(y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], h: f64, theta: f64, out: &mut [f64]) {
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = λy on [0, 1] with n steps: the global error of each method.
    fn exp_error(n: usize, adaptive: bool) -> f64 {
        let lam = -2.0;
        let mut f = |y: &[f64], dy: &mut [f64]| -> Result<(), ()> {
            dy[0] = lam * y[0];
            dy[1] = y[0];
            Ok(())
        };
        let mut b = StepBuffers::new(2);
        let mut y = vec![1.0, 0.0];
        let mut out = vec![0.0; 2];
        let h = 1.0 / n as f64;
        for _ in 0..n {
            f(&y, &mut b.k[0]).unwrap();
            if adaptive {
                dopri5_step(&y, h, &mut b, &mut out, &mut f).unwrap();
            } else {
                rk4_step(&y, h, &mut b, &mut out, &mut f).unwrap();
            }
            y.copy_from_slice(&out);
        }
        (y[0] - (lam).exp()).abs()
    }

    #[test]
    fn rk4_is_fourth_order() {
        let ratio = exp_error(20, false) / exp_error(40, false);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn dopri5_is_fifth_order_and_estimates_its_error() {
        // Halving the step divides the error by about 2⁵ = 32.
        let ratio = exp_error(20, true) / exp_error(40, true);
        assert!(ratio > 28.0 && ratio < 37.0, "error ratio {ratio}");
        // The embedded estimate tracks the true local error of one step.
        let mut f = |y: &[f64], dy: &mut [f64]| -> Result<(), ()> {
            dy[0] = -3.0 * y[0];
            Ok(())
        };
        let mut b = StepBuffers::new(1);
        let y = [1.0];
        let mut out = [0.0];
        f(&y, &mut b.k[0]).unwrap();
        dopri5_step(&y, 0.1, &mut b, &mut out, &mut f).unwrap();
        let true_err = (out[0] - (-0.3f64).exp()).abs();
        assert!(b.err[0].abs() > true_err && b.err[0].abs() < 1e3 * true_err.max(1e-16));
    }

    #[test]
    fn dense_output_is_fourth_order_and_exact_at_the_ends() {
        // y' = (y₂, −y₁): a rotation, y(t) = (cos t, −sin t) from (1, 0).
        fn rotation(y: &[f64], dy: &mut [f64]) -> Result<(), ()> {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
        let err_at = |h: f64| {
            let mut b = StepBuffers::new(2);
            let y0 = [1.0, 0.0];
            rotation(&y0, &mut b.k[0]).unwrap();
            let mut y1 = [0.0; 2];
            dopri5_step(&y0, h, &mut b, &mut y1, &mut rotation).unwrap();
            let mut out = [0.0; 2];
            dopri5_dense(&y0, &y1, &b, h, 0.0, &mut out);
            assert_eq!(out, y0);
            dopri5_dense(&y0, &y1, &b, h, 1.0, &mut out);
            assert!((out[0] - y1[0]).abs() < 1e-15 && (out[1] - y1[1]).abs() < 1e-15);
            dopri5_dense(&y0, &y1, &b, h, 0.4, &mut out);
            let t = 0.4 * h;
            (out[0] - t.cos()).abs().max((out[1] + t.sin()).abs())
        };
        let (e1, e2) = (err_at(0.2), err_at(0.1));
        // Local error O(h⁵): halving h divides it by about 32.
        assert!(e1 / e2 > 20.0, "{e1} {e2}");
        assert!(e1 < 1e-7, "{e1}");
    }

    #[test]
    fn hermite_reproduces_cubics() {
        // y = t³ − t on [0, 2]: exact for a cubic with exact end slopes.
        let (y0, f0, y1, f1) = ([0.0], [-1.0], [6.0], [11.0]);
        let mut out = [0.0];
        hermite(&y0, &f0, &y1, &f1, 2.0, 0.25, &mut out);
        let t = 0.5f64;
        assert!((out[0] - (t * t * t - t)).abs() < 1e-14);
    }
}
