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

/// How close to the ground a located touchdown leaves the foot, m.
pub(super) const HEIGHT_TOLERANCE: f64 = 1e-9;

/// How close to zero a located guard must come: 5e-5 of the weight for forces (1.1 mN for the
/// built-in robot, about 1e-6 s at the default jump's force rates; the dense output is good to
/// about 3e-4 N on 10 ms steps, so one real step usually suffices), 1e-9 m or m/s for heights,
/// slip speeds, 1e-4 m/s for the apex (1e-5 s, so about 1e-10 m of height: second order).
fn guard_tolerance(run: &Run, sw: &SimWorkspace, g: usize) -> f64 {
    match guard_kind(g, sw.armed.len()) {
        GuardKind::Apex => 1e-4,
        GuardKind::Normal(c) if sw.modes.mode(c) == FootMode::Airborne => HEIGHT_TOLERANCE,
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
    r.map_err(|cause| SimError::Dynamics { time: t + trial, cause })?;
    guards(run, sw, false);
    Ok(sw.guards_new[g])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::run::fixture::{job, start};

    /// A known guard function of time.
    type Guard<'a> = &'a dyn Fn(f64) -> f64;

    /// Illinois on `g` over [lo, hi] with tolerance `tol`: (point, slope, iterations).
    fn solve(g: impl Fn(f64) -> f64, lo: f64, hi: f64, tol: f64) -> (f64, f64, usize) {
        let mut stats = IntegratorStats::default();
        let (x, slope) = illinois(lo, g(lo), hi, g(hi), tol, &mut stats, |x, _| Ok(g(x))).unwrap();
        (x, slope, stats.event_iterations)
    }

    #[test]
    fn illinois_finds_known_roots_on_the_far_side_within_tolerance() {
        let tol = 1e-12;
        // (function, bracket, root, smallest |g'| on the bracket)
        let cases: [(Guard, f64, f64, f64, f64); 4] = [
            (&|x| 0.3 - x, 0.0, 1.0, 0.3, 1.0),
            (&|x| x.cos() - x, 0.0, 1.0, 0.739_085_133_215_160_6, 1.0),
            (
                &|x| (-5.0 * x).exp() - 0.1,
                0.0,
                2.0,
                10f64.ln() / 5.0,
                5.0 * (-10.0f64).exp(),
            ),
            (&|x| 1e-3 * (2.0 - x) * (1.0 + x * x), 0.5, 7.0, 2.0, 1e-3 * 1.25),
        ];
        for (k, (g, lo, hi, root, slope_min)) in cases.into_iter().enumerate() {
            let (x, slope, iterations) = solve(g, lo, hi, tol);
            assert!(x > lo && x <= hi, "case {k}: {x} outside the bracket");
            assert!(g(x) <= 0.0 && g(x).abs() < tol, "case {k}: g = {}", g(x));
            // g decreases through its root: the far side lies at or beyond it, by |g|/|g'|.
            assert!(
                x >= root - 1e-15 && x - root <= tol / slope_min + 1e-15,
                "case {k}: {x} vs {root}"
            );
            assert!(slope < 0.0, "case {k}: slope {slope}");
            // Superlinear: far fewer evaluations than bisection's 35–40 to reach 1e-12.
            println!("case {k}: {iterations} iterations");
            assert!(iterations <= 20, "case {k}: {iterations} iterations");
        }
        let (_, slope, iterations) = solve(|x| 0.3 - x, 0.0, 1.0, tol);
        assert_eq!(iterations, 1, "regula falsi is exact on a line");
        assert!((slope + 1.0).abs() < 1e-12, "the slope of 0.3 − x is −1, got {slope}");
    }

    #[test]
    fn illinois_stops_on_a_bracket_of_1e_10_s_and_passes_errors_on() {
        // A jump: no point within tolerance, so the bracket must close instead.
        let mut stats = IntegratorStats::default();
        let g = |x: f64| if x < 0.4 { 1.0 } else { -1.0 };
        let (x, _) = illinois(0.0, 1.0, 1.0, -1.0, 1e-6, &mut stats, |x, _| Ok(g(x))).unwrap();
        // The far side of the jump, close to it (each round shrinks the bracket).
        assert!(g(x) < 0.0 && x - 0.4 < 1e-6, "{x}");
        let failed = illinois(0.0, 1.0, 1.0, -1.0, 1e-6, &mut stats, |_, _| {
            Err(SimError::Scenario("boom".into()))
        });
        assert_eq!(failed, Err(SimError::Scenario("boom".into())));
    }

    #[test]
    fn first_crossing_is_the_earliest_active_guard_by_linear_estimate() {
        let job = job(|_| {});
        let mut sw = crate::sim::run::SimWorkspace::new(&job.robot);
        let (run, _) = start(&job, &mut sw);
        let n = sw.guards_old.len();
        let (apex, nc) = (n - 1, sw.armed.len());
        let set = |sw: &mut crate::sim::run::SimWorkspace, g: usize, a: f64, b: f64| {
            (sw.guards_old[g], sw.guards_new[g]) = (a, b);
        };
        for g in 0..n {
            set(&mut sw, g, 1.0, 1.0);
        }
        assert_eq!(first_crossing(&run, &sw, false), None);
        set(&mut sw, 0, 1.0, -1.0); // foot 0's normal force: at half the step
        set(&mut sw, PER_CONTACT, 1.0, -3.0); // foot 1's: at a quarter
        set(&mut sw, apex, 1.0, -1e3); // the apex is inactive on the ground
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: PER_CONTACT }));
        set(&mut sw, 2, 1.0, -9.0); // foot 0's load floor, stuck: at a tenth
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: 2 }));
        set(&mut sw, 1, 0.0, -1.0); // a guard already at zero does not cross
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: 2 }));
        // Airborne foot 0: no load guard; touchdown only once armed and moving down.
        sw.modes.set(0, FootMode::Airborne);
        set(&mut sw, 0, 1.0, -1e3);
        sw.rw.contact_vz[0] = -1.0;
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: PER_CONTACT }));
        sw.armed[0] = true;
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: 0 }));
        sw.rw.contact_vz[0] = 0.5;
        assert_eq!(first_crossing(&run, &sw, true), Some(Crossing { guard: PER_CONTACT }));
        assert_eq!(guard_kind(apex, nc), GuardKind::Apex);
    }

    #[test]
    fn a_located_liftoff_lies_inside_the_step_with_its_force_within_tolerance() {
        let job = job(|_| {});
        let mut sw = crate::sim::run::SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let nc = sw.armed.len();
        let (taken, g) = d.advance_to(
            &run,
            &mut sw,
            |sw, g| matches!(guard_kind(g, nc), GuardKind::Normal(c) if sw.modes.on_ground(c)),
        );
        let GuardKind::Normal(c) = guard_kind(g, nc) else {
            unreachable!()
        };
        assert!(
            sw.guards_old[g] > 0.0,
            "the foot pressed on the ground at the step's start"
        );
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        assert!(hs > 0.0 && hs <= taken, "located at {hs} s of a {taken} s step");
        let f = sw.rw.contact_force[c].z;
        assert_eq!(sw.guards_new[g], f, "the guard is the foot's normal force");
        assert!(
            f <= 0.0 && f.abs() < force_tolerance(&run),
            "normal force {f} N at the event"
        );
        assert!(force_tolerance(&run) < 2e-3, "5e-5 of the weight");
    }

    #[test]
    fn a_located_touchdown_has_the_foot_on_the_ground_within_a_nanometre() {
        let job = job(|s| s.end = EndCondition::TimeLimit);
        let mut sw = crate::sim::run::SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let nc = sw.armed.len();
        let (taken, g) = d.advance_to(
            &run,
            &mut sw,
            |sw, g| matches!(guard_kind(g, nc), GuardKind::Normal(c) if !sw.modes.on_ground(c)),
        );
        let GuardKind::Normal(c) = guard_kind(g, nc) else {
            unreachable!()
        };
        assert!(d.had_flight && sw.armed[c]);
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        assert!(hs > 0.0 && hs <= taken);
        let z = sw.rw.contact_height[c];
        assert!(z <= 0.0 && z > -1e-9, "foot height {z} m at touchdown");
        assert!(sw.rw.contact_vz[c] < 0.0, "the foot comes down");
    }

    #[test]
    fn the_located_apex_is_the_top_of_the_steps_root_trajectory() {
        let job = job(|_| {});
        let mut sw = crate::sim::run::SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let apex = sw.guards_new.len() - 1;
        let (taken, g) = d.advance_to(&run, &mut sw, |_, g| g == apex);
        assert_eq!(g, apex);
        let at = locate_apex(&run, &mut sw, d.t, taken, &mut d.stats).unwrap();
        assert!(at > 0.0 && at <= taken);
        let vz = guard_at(&run, &mut sw, d.t, taken, at, g, &mut d.stats).unwrap();
        assert!(vz <= 0.0 && vz > -1e-4, "root vertical velocity {vz} m/s at the apex");
        let mut y = vec![0.0; sw.y.len()];
        let mut height = |theta: f64| {
            interpolate(&run, &sw, taken, theta, &mut y);
            y[2]
        };
        let top = height(at / taken);
        let highest = (0..=200).map(|k| height(k as f64 / 200.0)).fold(f64::MIN, f64::max);
        assert!(highest - top < 1e-9, "apex {top} m, the step reaches {highest} m");
    }
}
