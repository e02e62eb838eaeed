//! Shared test support: a seeded generator and random simulator states of the jumping robot.

use crate::actuation::{Actuation, ActuatorOutput, Switching, actuation_update};
use crate::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use crate::pneumatics::ValveSchedule;
use crate::transmission::{Lever, LinearCam, Pulley, Transmission};

/// A small deterministic generator (SplitMix64).
pub(crate) struct Lcg(u64);

impl Lcg {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }

    /// Uniform in [0, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The built-in jumping robot's actuation.
pub(crate) fn robot() -> Actuation {
    parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in").unwrap()
}

/// One simulator evaluation at a random state (sigmoid switching, a random valve window).
pub(crate) struct SimPoint {
    pub tank_mass: f64,
    pub tank_pressure: f64,
    pub muscle_mass: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub out: Vec<ActuatorOutput>,
    pub act: Actuation,
}

/// Draw a random state and evaluate [`actuation_update`] there.
pub(crate) fn sim_point(act: &Actuation, rng: &mut Lcg) -> SimPoint {
    let mut act = act.clone();
    let n = act.actuators.len();
    let t_open = rng.range(0.0, 0.05);
    let t_close = t_open + rng.range(0.02, 0.2);
    let t = rng.range(-0.02, 0.3);
    for a in &mut act.actuators {
        a.valve = ValveSchedule::window(t_open, t_close).unwrap();
    }
    let tank_pressure_target = rng.range(1.5e5, 6.6e5);
    let tank_mass = act.tank.mass_at(&act.gas, tank_pressure_target);
    let mut muscle_mass = Vec::with_capacity(n);
    let mut q = Vec::with_capacity(n);
    let mut qd = Vec::with_capacity(n);
    for a in &act.actuators {
        let gauge = if rng.next() < 0.1 { 0.0 } else { rng.range(0.0, 4.6e5) };
        let c_guess = rng.range(0.0, 0.06);
        muscle_mass.push(act.gas.mass(act.gas.atmosphere + gauge, a.muscle.volume(c_guess).0));
        let theta = rng.range(-1.6, 0.3);
        q.push(a.attach_angle + theta / a.stretch_sign);
        qd.push(rng.range(-12.0, 12.0));
    }
    let mut out = vec![ActuatorOutput::default(); n];
    actuation_update(
        &act,
        t,
        Switching::Sigmoid,
        tank_mass,
        &muscle_mass,
        &q,
        &qd,
        &q,
        &mut out,
    );
    SimPoint {
        tank_mass,
        tank_pressure: act.tank.pressure(&act.gas, tank_mass),
        muscle_mass,
        q,
        qd,
        out,
        act,
    }
}

/// Assert the factor's Jacobian matches central differences with step `step` to `tol`
/// (for variables far from unit scale, e.g. mass flows of ~1e-3 kg/s).
#[track_caller]
pub(crate) fn assert_jacobians_with_step<L: crate::plan::graph::Linearize + ?Sized>(
    factor: &L,
    values: &crate::plan::graph::Values,
    step: f64,
    tol: f64,
) {
    let c = crate::plan::graph::check_jacobians(factor, values, step).unwrap();
    assert!(c.residual_mismatch <= 1e-12, "{}: {c:?}", factor.kind());
    assert!(c.max_error <= tol, "{}: {c:?}", factor.kind());
}

/// Pulleys, cams (growing, shrinking, constant radius) and levers.
pub(crate) fn transmissions() -> Vec<Transmission> {
    vec![
        Pulley::new(0.04).unwrap().into(),
        LinearCam::new(0.013, 0.038, 0.55).unwrap().into(),
        LinearCam::new(0.05, -0.012, 0.3).unwrap().into(),
        LinearCam::new(0.03, 0.0, 0.4).unwrap().into(),
        Lever::knee_exoskeleton().into(),
        Lever::new(0.06, 0.3, 0.25, 0.4).unwrap().into(),
    ]
}
