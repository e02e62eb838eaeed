//! Contact mode switches of the hybrid simulation, at a located event:
//!
//! - **liftoff** (any mode → airborne) when a foot's normal force reaches 0;
//! - **touchdown** (airborne → stuck) with a perfectly plastic impact; under Coulomb friction,
//!   if the sticking impulse would leave the friction cone the impact is redone with the
//!   tangential impulse limited to μ times the normal one, and the foot lands sliding;
//! - **slip** (stuck → sliding) when |F_t| reaches μ·F_n, along `d = −F_t/|F_t|` (friction then
//!   carries on as the stick force did, so the motion is continuous);
//! - **stick** (sliding → stuck) when the slip velocity along d reaches 0 and the stick force
//!   lies inside the cone; otherwise the foot slides on, along the new `−F_t/|F_t|`.
//!
//! After each switch the modes are settled: the dynamics are re-evaluated and any foot whose
//! mode is inconsistent (pulling on the ground, or stuck outside the cone) is switched again.

use super::contact_state::FootMode;
use super::events::{CONE_TOLERANCE, GuardKind, PER_CONTACT, guard_kind};
use super::result::{ContactEvent, ContactEventKind, IntegratorStats, SimError};
use super::run::{Run, SimWorkspace, stops_at_landing};
use super::step::eval_state;
use crate::multibody::frictional_plastic_impact;
use nalgebra::Vector3;

/// Normal force (fraction of the weight) at or below which a foot is taken off the ground.
const RELEASE_FRACTION: f64 = 1e-9;

/// What an event did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Switched {
    /// The apex of the flight: stop.
    Apex,
    /// A touchdown that ends the run (`[end] condition = "landing"`).
    Landed,
    /// Contact modes changed; the run goes on.
    Modes,
}

/// Settle the start modes (a foot the start pose would pull on is released; with Coulomb
/// friction a foot outside the cone starts sliding) and pin the stuck feet where they are.
pub(super) fn start_modes(
    run: &Run,
    sw: &mut SimWorkspace,
    events: &mut Vec<ContactEvent>,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    settle(run, sw, 0.0, events, stats)?;
    for c in 0..sw.anchor.len() {
        sw.anchor[c] = sw.rw.contact_position[c];
    }
    Ok(())
}

/// Switch modes for the crossing of guard `g` at time `t` (the state is at the event).
pub(super) fn on_event(
    run: &Run,
    sw: &mut SimWorkspace,
    g: usize,
    t: f64,
    had_flight: bool,
    events: &mut Vec<ContactEvent>,
    stats: &mut IntegratorStats,
) -> Result<Switched, SimError> {
    let nc = sw.armed.len();
    let event = |contact, kind| ContactEvent { time: t, contact, kind };
    let (c, normal) = match guard_kind(g, nc) {
        GuardKind::Apex => return Ok(Switched::Apex),
        // The load floor only ends a step there (for the friction demand): no switch.
        GuardKind::Load(_) => return Ok(Switched::Modes),
        GuardKind::Normal(c) => (c, true),
        GuardKind::Friction(c) => (c, false),
    };
    match (sw.modes.mode(c), normal) {
        (FootMode::Airborne, _) => {
            events.push(event(c, ContactEventKind::Touchdown));
            if stops_at_landing(run, had_flight) {
                return Ok(Switched::Landed);
            }
            touchdown(run, sw, c, t)?;
        }
        (_, true) => {
            // Release the foot, and any other whose normal force has come down to the same
            // level (a symmetric jump lifts both at once).
            let level = sw.rw.contact_force[c].z.max(0.0) + 1e-6 * run.weight;
            for k in 0..nc {
                if sw.modes.on_ground(k) && (k == c || sw.rw.contact_force[k].z <= level) {
                    sw.modes.set(k, FootMode::Airborne);
                    events.push(event(k, ContactEventKind::Liftoff));
                }
            }
        }
        (FootMode::Stuck, false) => {
            // Start sliding, with any other stuck foot at the cone's edge too (symmetry).
            let edge = sw.guards_new[g].max(0.0) + 1e-6 * run.weight;
            for k in 0..nc {
                if sw.modes.mode(k) == FootMode::Stuck && (k == c || sw.guards_new[PER_CONTACT * k + 1] <= edge) {
                    let direction = slip_direction(sw, k);
                    sw.modes.set(k, FootMode::Sliding { direction });
                    events.push(event(k, ContactEventKind::SlipStart));
                }
            }
        }
        (FootMode::Sliding { .. }, false) => {
            // Try to stick (settling slides it on if the stick force is outside the cone).
            let slow = 1e-9;
            for k in 0..nc {
                let sliding = matches!(sw.modes.mode(k), FootMode::Sliding { .. });
                if sliding && (k == c || sw.guards_new[PER_CONTACT * k + 1].abs() <= slow) {
                    sw.modes.set(k, FootMode::Stuck);
                    sw.anchor[k] = sw.rw.contact_position[k];
                    events.push(event(k, ContactEventKind::Stick));
                }
            }
        }
    }
    settle(run, sw, t, events, stats)?;
    Ok(Switched::Modes)
}

/// Re-evaluate and switch every foot whose mode is inconsistent until none is: a foot on the
/// ground with a normal force ≤ 0 lifts off; under Coulomb friction a stuck foot outside the
/// cone (always, when μ = 0) slides.
fn settle(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    events: &mut Vec<ContactEvent>,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let nc = sw.armed.len();
    for _ in 0..=2 * nc {
        eval_state(run, sw, t, stats)?;
        let mut changed = false;
        for c in 0..nc {
            let f = sw.rw.contact_force[c];
            let mode = sw.modes.mode(c);
            if mode.on_ground() && f.z <= RELEASE_FRACTION * run.weight {
                sw.modes.set(c, FootMode::Airborne);
                events.push(ContactEvent {
                    time: t,
                    contact: c,
                    kind: ContactEventKind::Liftoff,
                });
                changed = true;
            } else if mode == FootMode::Stuck
                && run.coulomb
                && (run.mu == 0.0 || f.x.hypot(f.y) > run.mu * f.z + CONE_TOLERANCE * run.weight)
            {
                let direction = slip_direction(sw, c);
                sw.modes.set(c, FootMode::Sliding { direction });
                events.push(ContactEvent {
                    time: t,
                    contact: c,
                    kind: ContactEventKind::SlipStart,
                });
                changed = true;
            }
        }
        if !changed {
            return Ok(());
        }
    }
    Err(SimError::Scenario(format!(
        "contact modes did not settle at t = {t:.6} s (friction μ = {})",
        run.mu
    )))
}

/// Direction a foot starts to slide in: against the tangential force that held it stuck
/// (friction then carries on as that force did), else along its horizontal velocity, else +x.
fn slip_direction(sw: &SimWorkspace, c: usize) -> Vector3<f64> {
    let f = sw.rw.contact_force[c];
    let v = sw.rw.contact_velocity[c];
    let ft = Vector3::new(-f.x, -f.y, 0.0);
    let vt = Vector3::new(v.x, v.y, 0.0);
    if ft.norm() > 0.0 {
        ft.normalize()
    } else if vt.norm() > 0.0 {
        vt.normalize()
    } else {
        Vector3::x()
    }
}

/// Touchdown of contact `c`: a perfectly plastic impact that sticks the foot, or, under
/// Coulomb friction when that impulse leaves the cone, one whose tangential impulse is μ times
/// the normal one against the foot's horizontal velocity (the foot then slides).
fn touchdown(run: &Run, sw: &mut SimWorkspace, c: usize, t: f64) -> Result<(), SimError> {
    let layout = run.layout;
    let v_range = layout.v()..layout.v() + layout.nv;
    let v_before = sw.rw.contact_velocity[c];
    sw.y_try[v_range.clone()].copy_from_slice(&sw.y[v_range.clone()]);
    sw.armed[c] = false;
    sw.anchor[c] = sw.rw.contact_position[c];
    sw.modes.set(c, FootMode::Stuck);
    impact(run, sw, t)?;
    if !run.coulomb {
        return Ok(());
    }
    let mut impulse = [Vector3::zeros(); 32];
    let n = sw.anchor.len().min(impulse.len());
    crate::multibody::ground_forces(
        &run.robot.model,
        &sw.rw.ws,
        sw.modes.stuck(),
        sw.modes.sliding(),
        &mut impulse[..n],
    );
    let p = impulse[c];
    if p.x.hypot(p.y) <= run.mu * p.z {
        return Ok(());
    }
    let vt = Vector3::new(v_before.x, v_before.y, 0.0);
    let direction = if vt.norm() > 0.0 {
        vt.normalize()
    } else {
        Vector3::new(-p.x, -p.y, 0.0).normalize()
    };
    sw.y[v_range.clone()].copy_from_slice(&sw.y_try[v_range]);
    sw.modes.set(c, FootMode::Sliding { direction });
    impact(run, sw, t)
}

/// Plastic impact of the feet on the ground in their current modes (velocity jump in `sw.y`).
fn impact(run: &Run, sw: &mut SimWorkspace, t: f64) -> Result<(), SimError> {
    let layout = run.layout;
    let SimWorkspace { rw, y, modes, .. } = sw;
    layout.configuration(y, &mut rw.config);
    let v = &mut y[layout.v()..layout.v() + layout.nv];
    frictional_plastic_impact(
        &run.robot.model,
        &mut rw.ws,
        &rw.config,
        v,
        modes.stuck(),
        modes.sliding(),
    )
    .map_err(|source| SimError::Dynamics { time: t, source })
}
