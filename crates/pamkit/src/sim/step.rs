//! One integration step of the robot in its current contact mode: adaptive Dormand–Prince
//! with step rejection, or fixed RK4; valves are read at the step's start so a step never
//! straddles a switch.

use super::integrator::{dopri5_dense, dopri5_step, error_norm, hermite, rk4_step};
use super::result::{IntegratorStats, SimError};
use super::run::{Run, SimWorkspace};
use crate::model::robot_derivative;

/// Take one accepted step from (t, `sw.y`, `sw.f0`) of at most `limit` (and the integrator's
/// largest step) into `sw.y_new` with `sw.f_new = f(y_new)` and the by-products of y_new in
/// `sw.rw`. `h` is the adaptive step proposal, updated. Returns the step taken, s.
pub(super) fn accepted_step(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    h: &mut f64,
    limit: f64,
    stats: &mut IntegratorStats,
) -> Result<f64, SimError> {
    let mut hs = h.min(run.max_step).min(limit);
    loop {
        step_from(run, sw, t, hs, stats)?;
        if !run.fixed {
            let e = error_norm(&sw.steps.err, &sw.y, &sw.y_new, &sw.atol, run.rtol);
            if e > 1.0 && hs > 1e-9 {
                stats.rejected += 1;
                hs *= (0.9 * e.powf(-0.2)).clamp(0.2, 0.9);
                continue;
            }
            *h = hs * (0.9 * e.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
        }
        break;
    }
    finish_step(run, sw, t, hs, stats)?;
    Ok(hs)
}

/// After [`step_from`]: normalise the quaternion and make `sw.f_new` and the by-products those
/// of y_new (Dormand–Prince's last stage was evaluated there — first same as last — so only a
/// fixed step needs a fresh evaluation; normalising moves y_new by round-off only).
pub(super) fn finish_step(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    run.layout.normalize(&mut sw.y_new);
    if run.fixed {
        eval_new(run, sw, t, hs, stats)
    } else {
        sw.f_new.copy_from_slice(&sw.steps.k[6]);
        Ok(())
    }
}

/// One step of size `hs` from (t, `sw.y`, `sw.f0`) into `sw.y_new` (valves held at `t`).
/// `sw.f0` must be the derivative at `(t, sw.y)` with the valves as they are at `t`: after a
/// valve switch or a mode change, evaluate it again first, or the first stage uses stale valves.
pub(super) fn step_from(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let SimWorkspace {
        rw,
        steps,
        y,
        y_new,
        f0,
        modes,
        ..
    } = sw;
    steps.k[0].copy_from_slice(f0);
    let mut f = |yy: &[f64], dy: &mut [f64]| eval(run, rw, modes, t, yy, dy, stats);
    let r = if run.fixed {
        rk4_step(y, hs, steps, y_new, &mut f)
    } else {
        dopri5_step(y, hs, steps, y_new, &mut f)
    };
    r.map_err(|cause| SimError::Dynamics { time: t, cause })
}

/// The state at fraction θ of the step just taken (from `sw.y` to `sw.y_new`, size `hs`) into
/// `out`: Dormand–Prince's fourth-order dense output, or a cubic Hermite for a fixed RK4 step.
pub(super) fn interpolate(run: &Run, sw: &SimWorkspace, hs: f64, theta: f64, out: &mut [f64]) {
    if run.fixed {
        hermite(&sw.y, &sw.f0, &sw.y_new, &sw.f_new, hs, theta, out);
    } else {
        dopri5_dense(&sw.y, &sw.y_new, &sw.steps, hs, theta, out);
    }
    run.layout.normalize(out);
}

/// Evaluate the dynamics at `sw.y_new` (the state `at` s into the step from `t`) into `sw.f_new`.
pub(super) fn eval_new(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    at: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let SimWorkspace {
        rw,
        y_new,
        f_new,
        modes,
        ..
    } = sw;
    eval(run, rw, modes, t, y_new, f_new, stats).map_err(|cause| SimError::Dynamics { time: t + at, cause })
}

/// Evaluate the dynamics at the current state `sw.y` into `sw.f0` (after a mode or valve switch).
pub(super) fn eval_state(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let SimWorkspace { rw, y, f0, modes, .. } = sw;
    eval(run, rw, modes, t, y, f0, stats).map_err(|cause| SimError::Dynamics { time: t, cause })
}

/// One counted evaluation of the robot's dynamics in the current contact modes, with hard
/// valves read at `vt`.
pub(super) fn eval(
    run: &Run,
    rw: &mut crate::model::RobotWorkspace,
    modes: &super::contact_state::ContactModes,
    vt: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut IntegratorStats,
) -> Result<(), crate::multibody::DynamicsError> {
    stats.evaluations += 1;
    robot_derivative(
        run.robot,
        rw,
        vt,
        run.scenario.valve_switching,
        y,
        modes.stuck(),
        modes.sliding(),
        dy,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::scenario::IntegratorChoice;
    use crate::sim::prepare::PreparedJump;
    use crate::sim::run::fixture::{Driver, job, reference, start, tolerance_units};

    /// Step the run past `until` s, as the run steps.
    fn past<'a>(job: &'a PreparedJump, sw: &mut SimWorkspace, until: f64) -> (Run<'a>, Driver) {
        let (run, mut d) = start(job, sw);
        while d.t < until {
            let hs = d.try_step(&run, sw);
            d.accept(&run, sw, hs, None);
        }
        (run, d)
    }

    #[test]
    fn an_accepted_dormand_prince_step_is_within_tolerance_of_a_much_tighter_run() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        for until in [0.0, 0.05, 0.12] {
            let (run, mut d) = past(&job, &mut sw, until);
            d.h = 0.01; // larger than the tolerance allows at the push: rejected, then accepted
            let taken = d.try_step(&run, &mut sw);
            assert!(taken > 0.0 && taken <= 0.01 && taken <= run.max_step);
            let estimate = error_norm(&sw.steps.err, &sw.y, &sw.y_new, &sw.atol, run.rtol);
            assert!(estimate <= 1.0, "accepted with an estimated error of {estimate}");
            let exact = reference(&run, &sw, d.t, taken);
            let e = tolerance_units(&run, &sw, &sw.y_new, &exact);
            println!(
                "t {:.4} s: step {taken:.3e} s, estimate {estimate:.3}, true {e:.3}",
                d.t
            );
            assert!(e <= 1.0, "at {} s the step is {e} tolerance units off", d.t);
            assert!(e > 0.0, "an inexact step must differ from the reference");
        }
    }

    #[test]
    fn dense_output_is_the_step_at_its_ends_and_the_trajectory_inside() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = past(&job, &mut sw, 0.05);
        let taken = d.try_step(&run, &mut sw);
        let mut out = vec![0.0; sw.y.len()];
        interpolate(&run, &sw, taken, 0.0, &mut out);
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-14 * x.abs().max(1.0));
        assert!(close(&out, &sw.y), "θ = 0 is the step's start");
        interpolate(&run, &sw, taken, 1.0, &mut out);
        assert!(close(&out, &sw.y_new), "θ = 1 is the step's end");
        for theta in [0.25, 0.5, 0.8] {
            interpolate(&run, &sw, taken, theta, &mut out);
            let exact = reference(&run, &sw, d.t, theta * taken);
            let e = tolerance_units(&run, &sw, &out, &exact);
            println!("θ {theta}: {e:.3} tolerance units");
            assert!(e < 1.0, "dense output at θ = {theta} is {e} tolerance units off");
        }
    }

    #[test]
    fn the_last_stage_is_the_derivative_at_the_new_state() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = past(&job, &mut sw, 0.05);
        d.try_step(&run, &mut sw);
        let mut f = vec![0.0; sw.y.len()];
        let (y, modes) = (sw.y_new.clone(), sw.modes.clone());
        eval(&run, &mut sw.rw, &modes, d.t, &y, &mut f, &mut d.stats).unwrap();
        for (i, (a, b)) in sw.f_new.iter().zip(&f).enumerate() {
            // Normalising the quaternion after the last stage moves y_new by round-off only.
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "f_new[{i}] {a} against f(y_new) {b}"
            );
        }
    }

    #[test]
    fn a_fixed_rk4_step_is_fourth_order_and_evaluates_its_end() {
        let job = job(|s| s.integrator = IntegratorChoice::Rk4 { step: 4e-3 });
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = past(&job, &mut sw, 0.05);
        let mut errors = Vec::new();
        for hs in [4e-3, 2e-3] {
            let mut h = hs;
            let taken = accepted_step(&run, &mut sw, d.t, &mut h, 1.0, &mut d.stats).unwrap();
            assert_eq!((taken, h), (hs, hs), "a fixed step is neither cut nor resized");
            let mut f = vec![0.0; sw.y.len()];
            let (y, modes) = (sw.y_new.clone(), sw.modes.clone());
            eval(&run, &mut sw.rw, &modes, d.t, &y, &mut f, &mut d.stats).unwrap();
            for (a, b) in sw.f_new.iter().zip(&f) {
                // Evaluations warm-start from the last one: equal to round-off.
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "finish_step: {a} against f(y_new) {b}"
                );
            }
            // The reference needs the adaptive run's tolerances (a fixed run has none).
            let dopri = Run {
                rtol: 1e-5,
                fixed: false,
                ..run
            };
            let mut from = sw.clone();
            for (i, a) in from.atol.iter_mut().enumerate() {
                *a = 1e-5
                    * if i >= run.layout.muscles() {
                        job.y0[i].abs().max(1e-9)
                    } else {
                        1.0
                    };
            }
            let exact = reference(&dopri, &from, d.t, hs);
            errors.push(
                sw.y_new
                    .iter()
                    .zip(&exact)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        // Local error O(h⁵): halving the step divides it by about 32.
        let ratio = errors[0] / errors[1];
        assert!((20.0..48.0).contains(&ratio), "error ratio {ratio} ({errors:?})");
    }

    #[test]
    fn step_from_reads_the_valves_at_the_step_start_only() {
        let job = job(|_| {}); // valves open over [0, 0.15) s
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = past(&job, &mut sw, 0.05);
        // A step starts from f0 = f(y) with the valves at its start (the run re-evaluates at a
        // switch), then holds them.
        let mut end_at = |t: f64, sw: &mut SimWorkspace| {
            eval_state(&run, sw, t, &mut d.stats).unwrap();
            step_from(&run, sw, t, 4e-3, &mut d.stats).unwrap();
            sw.y_new.clone()
        };
        let (open, open_late, sealed) = (end_at(0.1, &mut sw), end_at(0.149, &mut sw), end_at(0.15, &mut sw));
        // (Evaluations warm-start from the last one, so equal states agree to round-off.)
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(1.0));
        assert!(
            same(&open, &open_late),
            "a step straddling the switch keeps the valves of its start"
        );
        // Sealed, no air flows over the step; open, every muscle fills.
        let air = run.layout.muscles()..run.layout.tank();
        for i in air {
            let (filled, kept) = (open[i] - sw.y[i], sealed[i] - sw.y[i]);
            assert!(filled > 1e-6 * sw.y[i], "open muscles fill");
            assert!(
                kept.abs() < 1e-12 * sw.y[i],
                "sealed muscles keep their air: {kept:e} kg"
            );
        }
    }
}
