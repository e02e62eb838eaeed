//! Step-integrated valve window (thesis Eqs. 5.13 and 5.16 combined): the air a muscle
//! receives over one collocation step is the sigmoid window integrated exactly over the step
//! times the step's mean open-valve flow,
//!
//! ```text
//! m_{k+1} − m_k = W_k · ½(ṁ_open,k + ṁ_open,k+1),   W_k = ∫_{t_k}^{t_{k+1}} w(t) dt,
//! w(t) = S((t − t_o)/c) + S((−t − t_o)/c) − S((t − t_c)/c) − S((−t − t_c)/c).
//! ```
//!
//! Why: Eq. 5.13 sampled at the knots (then integrated by Eq. 5.16's trapezoid) only resolves
//! a valve switch when the sigmoid is wider than a step, and a wide sigmoid is a different
//! valve from the hard one the robot has (with c = 10 ms the simulated jump differs by up to
//! 1.5 cm). Integrated exactly, `W_k` is smooth in t_o, t_c and the knot times for any c, so
//! c can be 1 ms on 10–20 ms steps. Since `∫S(x/c)dx = c·ln(1 + eˣᐟᶜ)` (softplus), `W_k` is
//! closed-form.
//!
//! The mirrored terms `S((−t − τ)/c)` (method of images about t = 0) make the window integral
//! over t ≥ 0 equal the hard valve's for every t_o ≥ 0: a valve opening at 0 s is fully open
//! from the first instant, as the simulator's is, where a plain sigmoid would pass half the
//! flow at t = 0.
//!
//! Eq. 5.13 is printed as `S(·) − S(·)·ṁ_open`; the window multiplies the whole difference,
//! `[S((t − t_o)/c_o) − S((t − t_c)/c_c)]·ṁ_open` (Fig. 5.5), and pamkit uses one time constant
//! c = c_o = c_c.

use super::require_positive;
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};

/// The logistic sigmoid `S(x) = 1/(1 + e^−x)` (thesis Eq. 5.12), evaluated as
/// [`crate::pneumatics::sigmoid`] does (no overflow for large |x|); the derivative of
/// [`softplus`].
#[inline]
pub fn sigmoid<T: AdScalar>(x: T) -> T {
    if x.re() >= 0.0 {
        c::<T>(1.0) / (c::<T>(1.0) + (-x).exp())
    } else {
        let e = x.exp();
        e / (c::<T>(1.0) + e)
    }
}

/// `softplus(x) = ln(1 + eˣ)`, without overflow for large |x|.
#[inline]
pub fn softplus<T: AdScalar>(x: T) -> T {
    if x.re() > 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

/// `∫_{t0}^{t1} [S((t − τ)/c) + S((−t − τ)/c)] dt`: the integral of a mirrored sigmoid step at τ, s.
#[inline]
fn step_integral<T: AdScalar>(t0: T, t1: T, tau: T, time_constant: f64) -> T {
    let k = time_constant;
    let forward = softplus((t1 - tau) / k) - softplus((t0 - tau) / k);
    let mirror = softplus((-t0 - tau) / k) - softplus((-t1 - tau) / k);
    (forward + mirror) * k
}

/// The valve window integrated over `[t0, t1]` (s): `W = ∫ w(t) dt` for a valve open over
/// `[t_o, t_c]` with sigmoid time constant `time_constant`. As c → 0 it is the length of
/// `[t0, t1] ∩ [t_o, t_c]`.
pub fn window_integral<T: AdScalar>(t0: T, t1: T, t_open: T, t_close: T, time_constant: f64) -> T {
    step_integral(t0, t1, t_open, time_constant) - step_integral(t0, t1, t_close, time_constant)
}

/// Muscle air mass over one step with the valve window integrated exactly: keys
/// `(m_k, m_{k+1}, ṁ_open,k, ṁ_open,k+1, t_k, t_{k+1}, t_o, t_c)` — air masses (kg), open-valve
/// flows (kg/s, [`super::TubeFlow`]), knot times and valve times (s).
///
/// `r = (m_{k+1} − m_k − W·½(ṁ_open,k + ṁ_open,k+1)) / scale`.
#[derive(Debug, Clone)]
pub struct ValveStepMass {
    keys: [Key; 8],
    mass: [ScalarKey; 2],
    open_flow: [ScalarKey; 2],
    time: [ScalarKey; 2],
    t_open: ScalarKey,
    t_close: ScalarKey,
    time_constant: f64,
    scale: f64,
    noise: Noise,
}

impl ValveStepMass {
    /// One step of muscle `mass` with open-valve flows `open_flow` at knot times `time` and
    /// the valve times; sigmoid time constant `time_constant` (s, > 0); 1-D noise.
    pub fn new(
        mass: [ScalarKey; 2],
        open_flow: [ScalarKey; 2],
        time: [ScalarKey; 2],
        t_open: ScalarKey,
        t_close: ScalarKey,
        time_constant: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("valve_step_mass", &noise, 1)?;
        require_positive("valve_step_mass", "sigmoid time constant", time_constant)?;
        Ok(Self {
            keys: [
                mass[0].into(),
                mass[1].into(),
                open_flow[0].into(),
                open_flow[1].into(),
                time[0].into(),
                time[1].into(),
                t_open.into(),
                t_close.into(),
            ],
            mass,
            open_flow,
            time,
            t_open,
            t_close,
            time_constant,
            scale: 1.0,
            noise,
        })
    }

    /// Divide the residual by `scale` (kg, finite, > 0; e.g. 1e-6 for mg).
    pub fn with_scale(mut self, scale: f64) -> Result<Self, GraphError> {
        require_positive("valve_step_mass", "scale", scale)?;
        self.scale = scale;
        Ok(self)
    }
}

factor_base!(ValveStepMass, "valve_step_mass", 1);

impl Factor for ValveStepMass {
    const TANGENT_DIM: usize = 8;
    /// `(m_{k+1} − m_k − W·½(ṁ_open,k + ṁ_open,k+1)) / scale`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let (m0, m1) = (x.scalar(self.mass[0])?, x.scalar(self.mass[1])?);
        let (f0, f1) = (x.scalar(self.open_flow[0])?, x.scalar(self.open_flow[1])?);
        let w = window_integral(
            x.scalar(self.time[0])?,
            x.scalar(self.time[1])?,
            x.scalar(self.t_open)?,
            x.scalar(self.t_close)?,
            self.time_constant,
        );
        r[0] = (m1 - m0 - w * (f0 + f1) * c::<T>(0.5)) / self.scale;
        Ok(())
    }
}

/// The valve window's edge at `tau` clipped smoothly to `[t0, t1]`: `ũ = t1 − ∫_{t0}^{t1} step`,
/// so that the window over the interval is `[ũ_o, ũ_c]` with exactly the length
/// [`window_integral`] gives (t0 when the edge is long past, t1 when it is still to come).
#[inline]
fn clipped_edge<T: AdScalar>(t0: T, t1: T, tau: T, time_constant: f64) -> T {
    t1 - step_integral(t0, t1, tau, time_constant)
}

/// `∫₀^σ` of the quadratic Lagrange basis on the nodes 0, ½, 1, as weights of `(f_a, f_m, f_b)`.
#[inline]
fn quadratic_weights<T: AdScalar>(s: T) -> [T; 3] {
    let (s2, s3) = (s * s, s * s * s);
    [
        s3 * c::<T>(2.0 / 3.0) - s2 * c::<T>(1.5) + s,
        s2 * c::<T>(2.0) - s3 * c::<T>(4.0 / 3.0),
        s3 * c::<T>(2.0 / 3.0) - s2 * c::<T>(0.5),
    ]
}

/// The air through the valve over `[t_a, t_a + σ_end·H]` of an interval of length `H`: the
/// quadratic through the open-valve flows `f` at `t_a`, the midpoint and `t_b`, integrated over
/// the part of the span the window leaves open (edges clipped by [`clipped_edge`]), kg.
pub(super) fn interval_air<T: AdScalar>(
    f: [T; 3],
    ta: T,
    big_h: T,
    span_end: T,
    valve: (T, T),
    time_constant: f64,
) -> T {
    let t1 = ta + big_h * span_end;
    let open = (clipped_edge(ta, t1, valve.0, time_constant) - ta) / big_h;
    let close = (clipped_edge(ta, t1, valve.1, time_constant) - ta) / big_h;
    let (wc, wo) = (quadratic_weights(close), quadratic_weights(open));
    (0..3).fold(c::<T>(0.0), |acc, i| acc + f[i] * (wc[i] - wo[i])) * big_h
}

/// Muscle air mass over one Hermite–Simpson interval `a → m → b` with the valve window
/// integrated over each part (Eqs. 5.13 + 5.16, fourth-order in the step): the open-valve
/// flow is the quadratic through its three knot values, integrated over the window's open
/// part of `[t_a, t_m]` and of `[t_a, t_b]`, whose edges are the window's softplus integrals
/// ([`window_integral`]), so the air is smooth in every time and exact for a hard valve as
/// c → 0. Keys `(m_a, m_m, m_b, ṁ_open,a, ṁ_open,m, ṁ_open,b, t_a, t_b, t_o, t_c)`, the
/// midpoint time being `½(t_a + t_b)`.
///
/// `r = [(m_m − m_a − ∫_{t_a}^{t_m} w ṁ), (m_b − m_a − ∫_{t_a}^{t_b} w ṁ)] / scale`.
#[derive(Debug, Clone)]
pub struct ValveIntervalMass {
    keys: [Key; 10],
    mass: [ScalarKey; 3],
    open_flow: [ScalarKey; 3],
    time: [ScalarKey; 2],
    t_open: ScalarKey,
    t_close: ScalarKey,
    time_constant: f64,
    scale: f64,
    noise: Noise,
}

impl ValveIntervalMass {
    /// One interval of muscle `mass` at the knots a, m, b with open-valve flows `open_flow`
    /// there, end times `time = [t_a, t_b]` and the valve times; sigmoid time constant
    /// `time_constant` (s, > 0); 2-D noise.
    pub fn new(
        mass: [ScalarKey; 3],
        open_flow: [ScalarKey; 3],
        time: [ScalarKey; 2],
        t_open: ScalarKey,
        t_close: ScalarKey,
        time_constant: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("valve_interval_mass", &noise, 2)?;
        require_positive("valve_interval_mass", "sigmoid time constant", time_constant)?;
        Ok(Self {
            keys: [
                mass[0].into(),
                mass[1].into(),
                mass[2].into(),
                open_flow[0].into(),
                open_flow[1].into(),
                open_flow[2].into(),
                time[0].into(),
                time[1].into(),
                t_open.into(),
                t_close.into(),
            ],
            mass,
            open_flow,
            time,
            t_open,
            t_close,
            time_constant,
            scale: 1.0,
            noise,
        })
    }

    /// Divide the residuals by `scale` (kg, finite, > 0; e.g. 1e-6 for mg).
    pub fn with_scale(mut self, scale: f64) -> Result<Self, GraphError> {
        require_positive("valve_interval_mass", "scale", scale)?;
        self.scale = scale;
        Ok(self)
    }
}

factor_base!(ValveIntervalMass, "valve_interval_mass", 2);

impl Factor for ValveIntervalMass {
    const TANGENT_DIM: usize = 10;
    /// The air into the midpoint and into the end, each against the window-weighted flow.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let m = [
            x.scalar(self.mass[0])?,
            x.scalar(self.mass[1])?,
            x.scalar(self.mass[2])?,
        ];
        let f = [
            x.scalar(self.open_flow[0])?,
            x.scalar(self.open_flow[1])?,
            x.scalar(self.open_flow[2])?,
        ];
        let (ta, tb) = (x.scalar(self.time[0])?, x.scalar(self.time[1])?);
        let valve = (x.scalar(self.t_open)?, x.scalar(self.t_close)?);
        let big_h = tb - ta;
        let half = interval_air(f, ta, big_h, c::<T>(0.5), valve, self.time_constant);
        let whole = interval_air(f, ta, big_h, c::<T>(1.0), valve, self.time_constant);
        r[0] = (m[1] - m[0] - half) / self.scale;
        r[1] = (m[2] - m[0] - whole) / self.scale;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::Lcg;
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};

    /// The mirrored window at t by its definition.
    fn window(t: f64, to: f64, tc: f64, k: f64) -> f64 {
        sigmoid((t - to) / k) + sigmoid((-t - to) / k) - sigmoid((t - tc) / k) - sigmoid((-t - tc) / k)
    }

    #[test]
    fn sigmoid_matches_pneumatics_bit_for_bit() {
        let mut rng = Lcg::new(3);
        for _ in 0..1000 {
            let x = rng.range(-900.0, 900.0) * rng.next().powi(4);
            assert_eq!(sigmoid(x), crate::pneumatics::sigmoid(x));
        }
        assert_eq!(sigmoid(-1e4), 0.0);
        assert_eq!(sigmoid(1e4), 1.0);
    }

    #[test]
    fn softplus_is_stable_and_is_the_sigmoid_integral() {
        assert_eq!(softplus(-800.0), 0.0);
        assert_eq!(softplus(800.0), 800.0);
        assert!((softplus(0.0) - 2f64.ln()).abs() < 1e-15);
        // d/dx softplus = S(x), by central differences.
        for x in [-30.0f64, -3.0, -0.2, 0.0, 0.7, 4.0, 25.0] {
            let h = 1e-6;
            let d = (softplus(x + h) - softplus(x - h)) / (2.0 * h);
            assert!((d - sigmoid(x)).abs() < 1e-8, "x {x}: {d} vs {}", sigmoid(x));
        }
    }

    #[test]
    fn window_integral_matches_quadrature_of_the_window() {
        let mut rng = Lcg::new(11);
        for _ in 0..200 {
            let k = rng.range(5e-4, 0.02);
            let to = rng.range(0.0, 0.05);
            let tc = to + rng.range(0.0, 0.2);
            let t0 = rng.range(0.0, 0.3);
            let t1 = t0 + rng.range(1e-3, 0.03);
            // Composite Simpson with 4,000 panels.
            let n = 4000;
            let h = (t1 - t0) / n as f64;
            let mut s = window(t0, to, tc, k) + window(t1, to, tc, k);
            for i in 1..n {
                s += window(t0 + i as f64 * h, to, tc, k) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let quad = s * h / 3.0;
            let w = window_integral(t0, t1, to, tc, k);
            assert!((w - quad).abs() < 1e-9 * (t1 - t0), "{w} vs {quad}");
        }
    }

    #[test]
    fn sharp_window_is_the_overlap_with_the_open_interval_and_open_from_zero_is_exact() {
        let k = 1e-5;
        let overlap = |t0: f64, t1: f64, to: f64, tc: f64| (t1.min(tc) - t0.max(to)).max(0.0);
        for (t0, t1, to, tc) in [
            (0.0, 0.02, 0.0, 0.1),
            (0.09, 0.11, 0.0, 0.1),
            (0.0, 0.02, 0.01, 0.1),
            (0.2, 0.22, 0.0, 0.1),
            (0.03, 0.05, 0.035, 0.04),
        ] {
            let w = window_integral(t0, t1, to, tc, k);
            assert!(
                (w - overlap(t0, t1, to, tc)).abs() < 1e-6 * k.max(1e-3) + 2.0 * k,
                "{w}"
            );
        }
        // Opening at 0 s: the mirrored window is exactly 1 from t = 0 for any c.
        for k in [1e-3f64, 1e-2] {
            let w: f64 = window_integral(0.0, 0.02, 0.0, 10.0, k);
            assert!((w - 0.02).abs() < 1e-15, "{w}");
        }
    }

    #[test]
    fn zero_on_an_exact_step_and_jacobians_match() {
        let mut rng = Lcg::new(12);
        for _ in 0..60 {
            let k = rng.range(1e-3, 0.01);
            let (to, tc) = (rng.range(0.0, 0.03), rng.range(0.05, 0.15));
            let t0 = rng.range(0.0, 0.2);
            let t1 = t0 + rng.range(5e-3, 0.02);
            let (f0, f1) = (rng.range(0.0, 3e-3), rng.range(0.0, 3e-3));
            let m0 = rng.range(1e-4, 1e-3);
            let m1 = m0 + window_integral(t0, t1, to, tc, k) * 0.5 * (f0 + f1);
            let mut v = Values::new();
            let keys = [m0, m1, f0, f1, t0, t1, to, tc].map(|x| v.add_scalar(x));
            let f = ValveStepMass::new(
                [keys[0], keys[1]],
                [keys[2], keys[3]],
                [keys[4], keys[5]],
                keys[6],
                keys[7],
                k,
                Noise::constraint(1),
            )
            .unwrap()
            .with_scale(1e-6)
            .unwrap();
            let mut r = [0.0];
            f.evaluate(&v, &mut r).unwrap();
            assert!(r[0].abs() < 1e-3, "{}", r[0]);
            assert_jacobians_match_fd(&f, &v, 1e-5);
        }
    }

    /// The interval mass against quadrature of the window times the quadratic flow, exact for a
    /// quadratic flow under any window; fourth-order (×16 per halving over a fixed span) for a
    /// smooth flow through a valve open over the span; and its Jacobians match.
    #[test]
    fn interval_mass_is_the_window_weighted_quadratic_and_fourth_order() {
        let k = 1e-3;
        let quad = |t0: f64, t1: f64, flow: &dyn Fn(f64) -> f64, to: f64, tc: f64| {
            let n = 20000;
            let h = (t1 - t0) / n as f64;
            let g = |t: f64| window(t, to, tc, k) * flow(t);
            let mut s = g(t0) + g(t1);
            for i in 1..n {
                s += g(t0 + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            s * h / 3.0
        };
        let air_k = |ta: f64, tb: f64, f: [f64; 3], to: f64, tc: f64, span: f64, k: f64| {
            interval_air(f, ta, tb - ta, span, (to, tc), k)
        };
        let air = |ta, tb, f, to, tc, span| air_k(ta, tb, f, to, tc, span, k);
        // A quadratic flow, with the valve closing inside the interval and opening before it.
        let flow = |t: f64| 2e-3 + 0.03 * (t - 0.05) - 0.4 * (t - 0.05).powi(2);
        let (ta, tb, to, tc) = (0.05, 0.07, 0.0, 0.063);
        let f = [flow(ta), flow(0.5 * (ta + tb)), flow(tb)];
        let antiderivative = |t: f64| 2e-3 * t + 0.015 * (t - 0.05).powi(2) - 0.4 / 3.0 * (t - 0.05).powi(3);
        for span in [0.5, 1.0] {
            let t1 = ta + span * (tb - ta);
            let hard = antiderivative(t1.min(tc)) - antiderivative(ta.max(to));
            let smooth = quad(ta, t1, &flow, to, tc);
            // The sigmoid window's air, to O(c²ḟ) where the flow changes across an edge; and
            // as c → 0 exactly the hard valve's, as the simulator has it.
            let ours = air(ta, tb, f, to, tc, span);
            assert!(
                (ours - smooth).abs() < 2.0 * k * k * 0.03,
                "span {span}: {ours} vs sigmoid {smooth}"
            );
            let sharp = air_k(ta, tb, f, to, tc, span, 1e-7);
            assert!((sharp - hard).abs() < 1e-13, "span {span}: {sharp} vs hard {hard}");
        }
        // A smooth non-polynomial flow through an open valve: fourth order in the interval.
        let smooth = |t: f64| 1e-3 * (1.0 + (30.0 * t).cos());
        let mut prev: Option<f64> = None;
        for h in [0.01, 0.005, 0.0025] {
            let f = [smooth(0.1), smooth(0.1 + h / 2.0), smooth(0.1 + h)];
            let e = (air(0.1, 0.1 + h, f, 0.0, 10.0, 1.0) - quad(0.1, 0.1 + h, &smooth, 0.0, 10.0)).abs() / h;
            if let Some(p) = prev {
                assert!(p / e > 12.0 && p / e < 20.0, "h = {h}: ratio {}", p / e);
            }
            prev = Some(e);
        }
        let mut v = Values::new();
        let keys = [3e-4, 3.1e-4, 3.3e-4, f[0], f[1], f[2], ta, tb, 0.01, tc].map(|x| v.add_scalar(x));
        let factor = ValveIntervalMass::new(
            [keys[0], keys[1], keys[2]],
            [keys[3], keys[4], keys[5]],
            [keys[6], keys[7]],
            keys[8],
            keys[9],
            k,
            Noise::constraint(2),
        )
        .unwrap()
        .with_scale(1e-6)
        .unwrap();
        assert_jacobians_match_fd(&factor, &v, 1e-4);
        assert!(
            ValveIntervalMass::new(
                [keys[0]; 3],
                [keys[3]; 3],
                [keys[6]; 2],
                keys[8],
                keys[9],
                k,
                Noise::unit(1)
            )
            .is_err()
        );
    }

    #[test]
    fn bad_parameters_are_errors() {
        let mut v = Values::new();
        let k = [0.0; 8].map(|x| v.add_scalar(x));
        let make = |c: f64, n: usize| {
            ValveStepMass::new([k[0], k[1]], [k[2], k[3]], [k[4], k[5]], k[6], k[7], c, Noise::unit(n))
        };
        assert!(matches!(make(0.0, 1), Err(GraphError::InvalidParameter { .. })));
        assert!(matches!(make(1e-3, 2), Err(GraphError::DimensionMismatch { .. })));
        assert!(matches!(
            make(1e-3, 1).unwrap().with_scale(f64::NAN),
            Err(GraphError::InvalidParameter { .. })
        ));
    }
}
