//! Quasi-static equilibrium of one joint of the virtual arm (thesis §3.2.2: inertia is
//! negligible): τ_ext + (F_l(c_l) − F_r(c_r))·r = 0 with the contractions of
//! [`Arm2Dof::muscle_contractions`] (inextensible cables). Virtual bench.

use super::muscle::Inflated;
use crate::calib::arm::Arm2Dof;

/// Mechanical joint stops beyond the ±45° range, rad (chosen: 15° further).
pub const STOP_MARGIN_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Virtual bench: the torque residual g(q) = τ_ext + (F_l − F_r)·r (N·m) and dg/dq
/// (N·m/rad) at joint angle `q` of joint `joint` (0 or 1).
pub(crate) fn torque_residual(
    arm: &Arm2Dof,
    joint: usize,
    muscles: [&Inflated; 2],
    tau_ext: f64,
    q: f64,
) -> (f64, f64) {
    let r = arm.pulley_radius[joint];
    let d = r * (q - arm.nominal_angles[joint]);
    let (fl, dl) = muscles[0].force_and_slope(arm.nominal_contraction + d);
    let (fr, dr) = muscles[1].force_and_slope(arm.nominal_contraction - d);
    (tau_ext + Arm2Dof::joint_torque(fl, fr, r), r * r * (dl + dr))
}

/// Virtual bench: the equilibrium angle (rad) of joint `joint` with its [left, right]
/// muscles, external torque `tau_ext` (N·m) and a starting guess `q_guess` (rad).
/// Where both muscles are slack around the guess (g = 0 there) the joint stays put.
///
/// g(q) never rises with q (the left muscle slackens, the right one tightens), so the root is
/// bracketed by the joint stops at nominal ± (range + 15°); safeguarded Newton iterations
/// (bisection whenever a step leaves the bracket) converge to |g| < 1e-13 N·m. When g keeps
/// one sign over the whole range the joint rests on that stop.
pub(crate) fn joint_equilibrium(
    arm: &Arm2Dof,
    joint: usize,
    muscles: [&Inflated; 2],
    tau_ext: f64,
    q_guess: f64,
) -> f64 {
    let j = joint;
    let half = arm.joint_range[j] + STOP_MARGIN_RAD;
    let (mut lo, mut hi) = (arm.nominal_angles[j] - half, arm.nominal_angles[j] + half);
    let g = |q: f64| torque_residual(arm, j, muscles, tau_ext, q);
    let guess = if q_guess.is_finite() {
        q_guess.clamp(lo, hi)
    } else {
        0.5 * (lo + hi)
    };
    if g(guess).0 == 0.0 {
        return guess;
    }
    if g(lo).0 <= 0.0 {
        return lo;
    }
    if g(hi).0 >= 0.0 {
        return hi;
    }
    let mut q = guess;
    for _ in 0..200 {
        let (r, dr) = g(q);
        if r.abs() < 1e-13 {
            break;
        }
        if r > 0.0 {
            lo = q;
        } else {
            hi = q;
        }
        if hi - lo < 1e-15 {
            break;
        }
        let newton = if dr < 0.0 { q - r / dr } else { f64::NAN };
        q = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::bench::muscle::BenchMuscle;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn equilibrium_balances_the_torques() {
        let arm = Arm2Dof::thesis();
        let m = BenchMuscle::four();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut interior = 0;
        for _ in 0..2000 {
            let joint = rng.random_range(0..2usize);
            let a = m[2 * joint].inflated(rng.random_range(5e3..55e3));
            let b = m[2 * joint + 1].inflated(rng.random_range(5e3..55e3));
            let tau = rng.random_range(-0.3..0.3);
            let q = joint_equilibrium(&arm, joint, [&a, &b], tau, rng.random_range(-2.0..2.0));
            let half = arm.joint_range[joint] + STOP_MARGIN_RAD;
            let at_stop = (q - arm.nominal_angles[joint]).abs() >= half - 1e-12;
            if !at_stop {
                interior += 1;
                let (r, _) = torque_residual(&arm, joint, [&a, &b], tau, q);
                assert!(r.abs() < 1e-9, "residual {r} N·m at q {q}");
            }
        }
        assert!(interior > 1500, "{interior} interior solutions");
    }

    #[test]
    fn equal_pretensions_hold_the_nominal_pose() {
        let arm = Arm2Dof::thesis();
        let m = BenchMuscle::four()[0];
        let p = m.pressure_for_tension(arm.pretension, arm.nominal_contraction);
        let a = m.inflated(p);
        for joint in 0..2 {
            let q = joint_equilibrium(&arm, joint, [&a, &a], 0.0, 0.3);
            assert!((q - arm.nominal_angles[joint]).abs() < 1e-12);
        }
    }

    #[test]
    fn residual_slope_matches_finite_differences() {
        let arm = Arm2Dof::thesis();
        let m = BenchMuscle::four();
        let (a, b) = (m[0].inflated(30e3), m[1].inflated(20e3));
        let h = 1e-7;
        for q in [-0.6, -0.4, -0.2, 0.0] {
            let fd = (torque_residual(&arm, 0, [&a, &b], 0.0, q + h).0
                - torque_residual(&arm, 0, [&a, &b], 0.0, q - h).0)
                / (2.0 * h);
            let d = torque_residual(&arm, 0, [&a, &b], 0.0, q).1;
            assert!((fd - d).abs() < 1e-5 * d.abs().max(1e-3), "q {q}: {d} vs {fd}");
        }
    }
}
