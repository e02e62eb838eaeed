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
    r.map_err(|source| SimError::Dynamics { time: t, source })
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
    eval(run, rw, modes, t, y_new, f_new, stats).map_err(|source| SimError::Dynamics { time: t + at, source })
}

/// Evaluate the dynamics at the current state `sw.y` into `sw.f0` (after a mode or valve switch).
pub(super) fn eval_state(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let SimWorkspace { rw, y, f0, modes, .. } = sw;
    eval(run, rw, modes, t, y, f0, stats).map_err(|source| SimError::Dynamics { time: t, source })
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
