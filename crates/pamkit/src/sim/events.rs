//! Guard functions of the hybrid simulation and the location of their zero crossings inside a
//! step. Each contact has three guards ([`GuardKind`]): its normal force (on the ground:
//! liftoff at 0) or height (airborne: touchdown at 0); with Coulomb stick–slip, the friction
//! cone margin `μ·F_n − |F_t|` of a stuck foot (slip at 0) or the slip speed `v·d` of a
//! sliding one (stick at 0); and, for a stuck foot, its normal force less 2 % of the weight
//! (a step ends there, so the friction demand is measured where the load rule stops counting).
//! The last guard is the root's vertical velocity (apex).

use super::contact_state::FootMode;
use super::result::{IntegratorStats, SimError};
use super::run::{Run, SimWorkspace};
use super::step::{eval, finish_step, interpolate, step_from};
use crate::description::scenario::{EndCondition, LOADED_FRACTION};

/// A stuck foot's cone margin is offset by this fraction of the weight, so that a foot the
/// settling accepted as inside the cone ([`CONE_TOLERANCE`]) starts with a positive guard.
pub(super) const CONE_TOLERANCE: f64 = 1e-12;

/// Guards per contact.
pub(super) const PER_CONTACT: usize = 3;

/// What a guard watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum GuardKind {
    /// Normal force (on the ground) or height (airborne) of a contact.
    Normal(usize),
    /// Friction cone margin (stuck) or slip speed (sliding) of a contact.
    Friction(usize),
    /// Normal force of a stuck contact above the friction-demand floor.
    Load(usize),
    /// The root's vertical velocity.
    Apex,
}

/// The kind of guard `g` among `nc` contacts.
pub(super) fn guard_kind(g: usize, nc: usize) -> GuardKind {
    if g >= PER_CONTACT * nc {
        return GuardKind::Apex;
    }
    match g % PER_CONTACT {
        0 => GuardKind::Normal(g / PER_CONTACT),
        1 => GuardKind::Friction(g / PER_CONTACT),
        _ => GuardKind::Load(g / PER_CONTACT),
    }
}

/// A guard that changed sign during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Crossing {
    /// Guard index (see [`guard_kind`]).
    pub guard: usize,
}

/// Fill `sw.guards_old` (`old`) or `sw.guards_new` from the last evaluation's by-products.
pub(super) fn guards(run: &Run, sw: &mut SimWorkspace, old: bool) {
    let SimWorkspace {
        rw,
        modes,
        guards_old,
        guards_new,
        ..
    } = sw;
    let out = if old { guards_old } else { guards_new };
    let nc = rw.contact_height.len();
    // Located just past the crossing, i.e. within the force tolerance above the floor.
    let floor = LOADED_FRACTION * run.weight + force_tolerance(run);
    for c in 0..nc {
        let f = rw.contact_force[c];
        let (normal, second) = match modes.mode(c) {
            FootMode::Airborne => (rw.contact_height[c], 1.0),
            FootMode::Stuck if run.stick_slip() => {
                (f.z, run.mu * f.z - f.x.hypot(f.y) + 2.0 * CONE_TOLERANCE * run.weight)
            }
            FootMode::Sliding { direction } if run.stick_slip() => (f.z, rw.contact_velocity[c].dot(&direction)),
            _ => (f.z, 1.0),
        };
        let load = if modes.mode(c) == FootMode::Stuck {
            f.z - floor
        } else {
            1.0
        };
        out[PER_CONTACT * c] = normal;
        out[PER_CONTACT * c + 1] = second;
        out[PER_CONTACT * c + 2] = load;
    }
    out[PER_CONTACT * nc] = rw.root_vz;
}

/// The guard that crossed zero first in the step just taken (by linear estimate), if any.
pub(super) fn first_crossing(run: &Run, sw: &SimWorkspace, had_flight: bool) -> Option<Crossing> {
    let nc = sw.armed.len();
    let mut best: Option<(usize, f64)> = None;
    for g in 0..=PER_CONTACT * nc {
        let active = match guard_kind(g, nc) {
            GuardKind::Apex => sw.modes.in_flight() && had_flight && run.scenario.end == EndCondition::Apex,
            // Touchdown only once the foot has cleared the ground since it lifted off.
            GuardKind::Normal(c) if sw.modes.mode(c) == FootMode::Airborne => sw.armed[c] && sw.rw.contact_vz[c] < 0.0,
            GuardKind::Normal(_) => true,
            GuardKind::Friction(c) => sw.modes.on_ground(c) && run.stick_slip(),
            GuardKind::Load(c) => sw.modes.mode(c) == FootMode::Stuck,
        };
        let (a, b) = (sw.guards_old[g], sw.guards_new[g]);
        if active && a > 0.0 && b <= 0.0 {
            let frac = a / (a - b);
            if best.is_none_or(|(_, f)| frac < f) {
                best = Some((g, frac));
            }
        }
    }
    best.map(|(guard, _)| Crossing { guard })
}

/// Locate guard `g`'s crossing inside the step (t, t + hs): Illinois (regula falsi) on the
/// step's dense output (one evaluation per iteration) finds it cheaply, then secant iterations
/// on real steps refine it where the interpolant is not accurate enough, leaving the state at
/// the end of a real step just past the crossing (guard ≤ 0, within tolerance). Returns that
/// step, s.
pub(super) fn locate_event(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    g: usize,
    stats: &mut IntegratorStats,
) -> Result<f64, SimError> {
    let tol = guard_tolerance(run, sw, g);
    let (guess, mut slope) = locate_on_dense_output(run, sw, t, hs, g, tol, stats)?;
    let mut real = |h: f64, stats: &mut IntegratorStats| -> Result<f64, SimError> {
        step_from(run, sw, t, h, stats)?;
        finish_step(run, sw, t, h, stats)?;
        guards(run, sw, false);
        Ok(sw.guards_new[g])
    };
    let (mut h, mut gh) = (guess, real(guess, stats)?);
    for _ in 0..8 {
        if gh <= 0.0 && gh.abs() < tol {
            break;
        }
        // Newton-like step on the secant slope; aim a little past zero so the state ends past it.
        let target = if gh > 0.0 { -0.5 * tol } else { 0.0 };
        let next = (h + (target - gh) / slope).clamp(0.0, hs);
        stats.event_iterations += 1;
        let gn = real(next, stats)?;
        if next != h && gn != gh {
            slope = (gn - gh) / (next - h);
        }
        (h, gh) = (next, gn);
    }
    if gh > 0.0 {
        // The refinement did not get past the crossing (it can stall at the step's start when
        // the guard is within tolerance there): the whole step, which crosses, is the event.
        real(hs, stats)?;
        h = hs;
    }
    Ok(h)
}

/// The apex inside the step (t, t + hs), on the step's dense output only (its height is second
/// order in the time error, and the run stops there): the offset into the step, s.
pub(super) fn locate_apex(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    stats: &mut IntegratorStats,
) -> Result<f64, SimError> {
    let g = PER_CONTACT * sw.armed.len();
    let tol = guard_tolerance(run, sw, g);
    Ok(locate_on_dense_output(run, sw, t, hs, g, tol, stats)?.0)
}

/// Illinois on the dense output for guard `g`, aimed at −tol/2 so that a real step to the
/// result usually lands just past the crossing: the offset found and the guard's slope there.
fn locate_on_dense_output(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    g: usize,
    tol: f64,
    stats: &mut IntegratorStats,
) -> Result<(f64, f64), SimError> {
    let aim = 0.5 * tol;
    let (g0, g_end) = (sw.guards_old[g], sw.guards_new[g]);
    illinois(0.0, g0 + aim, hs, g_end + aim, 0.25 * tol, stats, |trial, stats| {
        Ok(guard_at(run, sw, t, hs, trial, g, stats)? + aim)
    })
}

/// Regula falsi with the Anderson–Björck modification (an improved Illinois) for the crossing of a guard from `g_lo > 0` at `lo` to
/// `g_hi ≤ 0` at `hi`: the last point found on the far side (guard ≤ 0) within `tol` of zero
/// or a bracket of 1e-10 s, and the guard's slope there (from the final unmodified bracket).
fn illinois(
    mut lo: f64,
    g_lo0: f64,
    mut hi: f64,
    g_hi0: f64,
    tol: f64,
    stats: &mut IntegratorStats,
    mut guard: impl FnMut(f64, &mut IntegratorStats) -> Result<f64, SimError>,
) -> Result<(f64, f64), SimError> {
    let (mut g_lo, mut g_hi) = (g_lo0, g_hi0);
    let (mut true_lo, mut true_hi) = (g_lo0, g_hi0);
    let mut side = 0;
    for _ in 0..60 {
        if hi - lo < 1e-10 {
            break;
        }
        let mut trial = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
        if !(trial > lo && trial < hi) {
            trial = 0.5 * (lo + hi);
        }
        stats.event_iterations += 1;
        let gt = guard(trial, stats)?;
        // Anderson–Björck: when the same end moves twice, shrink the other end's value by
        // 1 − g_new/g_old (by half if that is not positive), which converges faster than halving.
        if gt > 0.0 {
            if side == -1 {
                let m = 1.0 - gt / true_lo;
                g_hi *= if m > 0.0 { m } else { 0.5 };
            }
            (lo, g_lo, true_lo) = (trial, gt, gt);
            side = -1;
        } else {
            if side == 1 {
                let m = 1.0 - gt / true_hi;
                g_lo *= if m > 0.0 { m } else { 0.5 };
            }
            (hi, g_hi, true_hi) = (trial, gt, gt);
            side = 1;
            if gt.abs() < tol {
                break;
            }
        }
    }
    Ok((hi, (true_hi - true_lo) / (hi - lo).max(1e-300)))
}

/// How close to zero a located guard must come: 5e-5 of the weight for forces (1.1 mN for the
/// built-in robot, about 1e-6 s at the default jump's force rates; the dense output is good to
/// about 3e-4 N on 10 ms steps, so one real step usually suffices), 1e-9 m or m/s for heights,
/// slip speeds, 1e-4 m/s for the apex (1e-5 s, so about 1e-10 m of height: second order).
fn guard_tolerance(run: &Run, sw: &SimWorkspace, g: usize) -> f64 {
    match guard_kind(g, sw.armed.len()) {
        GuardKind::Apex => 1e-4,
        GuardKind::Normal(c) if sw.modes.mode(c) == FootMode::Airborne => 1e-9,
        GuardKind::Friction(c) if sw.modes.mode(c) != FootMode::Stuck => 1e-9,
        _ => force_tolerance(run),
    }
}

/// Tolerance of a located force guard, N (5e-5 of the weight).
fn force_tolerance(run: &Run) -> f64 {
    5e-5 * run.weight
}

/// Guard `g` at `trial` s into the step, on the step's dense output.
fn guard_at(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    trial: f64,
    g: usize,
    stats: &mut IntegratorStats,
) -> Result<f64, SimError> {
    let mut y_try = std::mem::take(&mut sw.y_try);
    interpolate(run, sw, hs, trial / hs, &mut y_try);
    let r = eval(run, &mut sw.rw, &sw.modes, t, &y_try, &mut sw.f_try, stats);
    sw.y_try = y_try;
    r.map_err(|source| SimError::Dynamics {
        time: t + trial,
        source,
    })?;
    guards(run, sw, false);
    Ok(sw.guards_new[g])
}
