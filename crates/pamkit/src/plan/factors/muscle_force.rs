//! Muscle force from gauge pressure and contraction, the generic twin of
//! [`crate::muscle::Muscle::force`] for every force model of pamkit:
//!
//! - [`MuscleForce::MeshSmooth`]: the smooth mesh-muscle model ([`crate::muscle::MeshSmooth`]):
//!   the cubic `(x − x0)²(αx + β)` on 0 ≤ x < x0(g), the line `f0 − kx` when stretched, zero at
//!   g ≤ 0 or beyond x0, with x0(g) held at its peak above the quartic's peak pressure;
//! - [`MuscleForce::Surface`]: a polynomial surface F(c, p) (thesis Eq. 4.17 or a fit), clipped at
//!   zero and continued linearly when stretched ([`crate::muscle::PolySurface`]);
//! - [`MuscleForce::McKibben`]: the ideal McKibben muscle (thesis Eq. 4.16).
//!
//! The length scale applies as `F_s(p, c) = F(p, c/s)`.

use super::require_positive;
use crate::muscle::mesh_smooth::{F0, K, X0};
use crate::muscle::{McKibben, MeshSmooth, Muscle, MuscleForce, PolySurface};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c as lift;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use crate::pneumatics::Gas;
use std::f64::consts::PI;

/// The x0 quartic of the mesh model, cm at g kPa.
fn x0_poly<T: AdScalar>(g: T) -> T {
    g * (g * (g * (g * X0[4] + X0[3]) + X0[2]) + X0[1]) + X0[0]
}

/// [`MeshSmooth::eval_kpa_cm`]'s force (N) at gauge pressure `g` (kPa) and contraction `x` (cm).
fn mesh_smooth<T: AdScalar>(m: &MeshSmooth, g: T, x: T) -> T {
    let zero = lift::<T>(0.0);
    if g.re() <= 0.0 {
        return zero;
    }
    let (f0, k) = (g * F0, g * K);
    if x.re() < 0.0 {
        return f0 - k * x;
    }
    let x0 = if m.hold_x0_beyond_peak && g.re() > m.peak_kpa() {
        lift(m.max_contraction_cm(m.peak_kpa()).0)
    } else {
        x0_poly(g)
    };
    if x.re() >= x0.re() || x0.re() <= 0.0 {
        return zero;
    }
    let beta = f0 / (x0 * x0);
    let alpha = (f0 * 2.0 / x0 - k) / (x0 * x0);
    let e = x - x0;
    let lin = alpha * x + beta;
    e * e * lin
}

/// [`PolySurface`]'s force (N) at gauge pressure `p` (Pa) and contraction `c` (m).
fn surface<T: AdScalar>(s: &PolySurface, p: T, c: T) -> T {
    let zero = lift::<T>(0.0);
    let stretched = c.re() < 0.0;
    let cc = if stretched { zero } else { c };
    let mut f = zero;
    for t in &s.terms {
        f += cc.powi(t.c_power as i32) * t.coef * p.powi(t.p_power as i32);
    }
    let f = if f.re() > 0.0 { f } else { zero };
    if stretched { f + (-c) * s.stretch_stiffness } else { f }
}

/// Ideal McKibben force (thesis Eq. 4.16), N.
fn mckibben<T: AdScalar>(m: &McKibben, p: T, c: T) -> T {
    let (b, n) = (m.thread_length, m.turns);
    let l = lift::<T>(m.rest_length) - c;
    let k = 4.0 * PI * n * n;
    let shape = (l * l * 3.0 - b * b) / k;
    if p.re() <= 0.0 || shape.re() <= 0.0 {
        lift(0.0)
    } else {
        p * shape
    }
}

/// Muscle force (N) at gauge pressure `p_gauge` (Pa) and contraction `c` (m): the generic
/// [`Muscle::force`].
pub fn muscle_force<T: AdScalar>(muscle: &Muscle, p_gauge: T, c: T) -> T {
    let c = c / muscle.length_scale;
    match &muscle.force {
        MuscleForce::MeshSmooth(m) => mesh_smooth(m, p_gauge * 1e-3, c * 1e2),
        MuscleForce::Surface(s) => surface(s, p_gauge, c),
        MuscleForce::McKibben(m) => mckibben(m, p_gauge, c),
    }
}

/// Muscle force factor (thesis §4.3, Eq. 4.17 / the mesh model; Fig. 5.4): keys `(F, p, c)` —
/// muscle force (N), **absolute** muscle pressure (Pa) and contraction (m).
///
/// `r = F − F_model(p − p_atm, c)`, in N.
#[derive(Debug, Clone)]
pub struct MuscleForceFactor {
    keys: [Key; 3],
    force: ScalarKey,
    pressure: ScalarKey,
    contraction: ScalarKey,
    muscle: Muscle,
    atmosphere: f64,
    noise: Noise,
}

impl MuscleForceFactor {
    /// The force of `muscle` with gauge pressures taken against `gas.atmosphere`; 1-D noise.
    pub fn new(
        force: ScalarKey,
        pressure: ScalarKey,
        contraction: ScalarKey,
        muscle: &Muscle,
        gas: &Gas,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("muscle_force", &noise, 1)?;
        require_positive("muscle_force", "length scale", muscle.length_scale)?;
        super::require_finite("muscle_force", "atmospheric pressure", gas.atmosphere)?;
        Ok(Self {
            keys: [force.into(), pressure.into(), contraction.into()],
            force,
            pressure,
            contraction,
            muscle: muscle.clone(),
            atmosphere: gas.atmosphere,
            noise,
        })
    }
}

factor_base!(MuscleForceFactor, "muscle_force", 1);

impl Factor for MuscleForceFactor {
    const TANGENT_DIM: usize = 3;
    /// `F − F_model(p − p_atm, c)`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let p = x.scalar(self.pressure)? - self.atmosphere;
        let model = muscle_force(&self.muscle, p, x.scalar(self.contraction)?);
        r[0] = x.scalar(self.force)? - model;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, assert_jacobians_with_step, robot, sim_point};
    use crate::plan::graph::{Linearize, Values};
    use num_dual::Dual64;

    fn muscles() -> Vec<Muscle> {
        let mesh = Muscle::mesh_reference();
        let mut out = vec![
            mesh.clone(),
            Muscle {
                force: MuscleForce::MeshSmooth(MeshSmooth::new(false)),
                ..mesh.clone()
            },
            Muscle {
                length_scale: 1.7,
                ..mesh.clone()
            },
            Muscle {
                force: MuscleForce::Surface(PolySurface::mesh_reference_cubic()),
                ..mesh.clone()
            },
            Muscle {
                force: MuscleForce::Surface(PolySurface::eq_4_17([1.0, -2.0, 3.0, -4.0, 5.0, -6.0, 7.0])),
                length_scale: 1.3,
                ..mesh.clone()
            },
        ];
        out.push(Muscle {
            force: MuscleForce::McKibben(McKibben {
                thread_length: 0.25,
                turns: 3.0,
                rest_length: 0.21,
            }),
            ..mesh
        });
        out
    }

    #[test]
    fn matches_muscle_force_and_its_partials_at_random_points() {
        let mut rng = Lcg::new(41);
        for (k, m) in muscles().iter().enumerate() {
            let mut positive = 0;
            for _ in 0..4000 {
                let p = rng.range(-5e4, 6.5e5);
                let c = rng.range(-0.02, 0.09);
                let e = m.force(p, c);
                let f = muscle_force(m, p, c);
                assert!(
                    (f - e.force).abs() <= 1e-12 * e.force.abs().max(1.0),
                    "model {k}: p {p} c {c}: {f} vs {}",
                    e.force
                );
                let dp = muscle_force(m, Dual64::from_re(p).derivative(), Dual64::from_re(c)).eps;
                let dc = muscle_force(m, Dual64::from_re(p), Dual64::from_re(c).derivative()).eps;
                assert!(
                    (dp - e.d_pressure).abs() <= 1e-9 * e.d_pressure.abs().max(1e-6),
                    "model {k}: ∂F/∂p {dp} vs {}",
                    e.d_pressure
                );
                assert!(
                    (dc - e.d_contraction).abs() <= 1e-9 * e.d_contraction.abs().max(1.0),
                    "model {k}: ∂F/∂c {dc} vs {}",
                    e.d_contraction
                );
                positive += usize::from(e.force > 0.0);
            }
            assert!(positive > 500, "model {k}: only {positive} points with force");
        }
    }

    #[test]
    fn zero_on_simulated_states_and_jacobians_match() {
        let act = robot();
        let mut rng = Lcg::new(42);
        let mut taut = 0;
        for _ in 0..60 {
            let s = sim_point(&act, &mut rng);
            for (i, o) in s.out.iter().enumerate() {
                let b = &o.balance;
                taut += usize::from(b.taut);
                let mut v = Values::new();
                let k = [b.force, b.pressure, b.contraction].map(|x| v.add_scalar(x));
                let f = MuscleForceFactor::new(
                    k[0],
                    k[1],
                    k[2],
                    &act.actuators[i].muscle,
                    &act.gas,
                    Noise::constraint(1),
                )
                .unwrap();
                let mut r = [0.0];
                f.evaluate(&v, &mut r).unwrap();
                // The balance is solved to ~1e-13 m in c, so F = k·δ agrees to ~1e-10 relative + k·1e-12 m when taut.
                // A slack muscle sits where its gauge pressure reaches zero (or at x0), found by
                // bisection to ~1e-12 m, where the model's force is then a few 1e-8 N.
                let tol = if b.taut { 1e-10 * b.force + 1e-8 } else { 1e-6 };
                let m = &act.actuators[i].muscle;
                let f64_model = m.force(b.pressure - act.gas.atmosphere, b.contraction).force;
                assert!(
                    r[0].abs() <= tol,
                    "actuator {i}: r = {} (F = {}, f64 model {f64_model}, taut {}, c {}, p {})",
                    r[0],
                    b.force,
                    b.taut,
                    b.contraction,
                    b.pressure
                );
            }
        }
        assert!(taut > 50, "only {taut} taut states sampled");
        for m in muscles() {
            for _ in 0..60 {
                let mut v = Values::new();
                let k = [rng.range(0.0, 900.0), rng.range(0.9e5, 6e5), rng.range(-0.02, 0.08)].map(|x| v.add_scalar(x));
                let f = MuscleForceFactor::new(k[0], k[1], k[2], &m, &act.gas, Noise::unit(1)).unwrap();
                // One FD step for Pa and m: a loose check (the partials are compared with the
                // simulator's analytic ones to 1e-9 above).
                assert_jacobians_with_step(&f, &v, 1e-6, 1e-4);
            }
        }
    }

    #[test]
    fn degenerate_inputs_and_bad_construction() {
        let gas = Gas::default();
        for m in muscles() {
            for (p, c) in [
                (0.0, 0.0),
                (gas.atmosphere, 0.0),
                (gas.atmosphere, -1.0),
                (1e7, 0.5),
                (-1e5, 0.02),
            ] {
                let mut v = Values::new();
                let k = [0.0, p, c].map(|x| v.add_scalar(x));
                let f = MuscleForceFactor::new(k[0], k[1], k[2], &m, &gas, Noise::unit(1)).unwrap();
                let (mut r, mut j) = ([0.0], [0.0; 3]);
                f.linearize(&v, &mut r, &mut j).unwrap();
                assert!(r[0].is_finite() && j.iter().all(|x| x.is_finite()), "p {p} c {c}");
            }
        }
        let mut v = Values::new();
        let k = [0.0, 0.0, 0.0].map(|x| v.add_scalar(x));
        let m = Muscle::mesh_reference();
        assert!(matches!(
            MuscleForceFactor::new(k[0], k[1], k[2], &m, &gas, Noise::unit(3)),
            Err(GraphError::DimensionMismatch { .. })
        ));
        let bad = Muscle {
            length_scale: -1.0,
            ..m
        };
        assert!(MuscleForceFactor::new(k[0], k[1], k[2], &bad, &gas, Noise::unit(1)).is_err());
    }
}
