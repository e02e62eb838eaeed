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
//! mode is inconsistent (pulling on the ground, or stuck outside the cone) is switched again;
//! a foot starting to slide the way Coulomb's law forbids (friction pushing it along its own
//! motion, a Painlevé-type runaway of the normal force) is turned, or lifted off if it can
//! neither stick nor slide and separating is consistent.

use super::contact_state::FootMode;
use super::events::{CONE_TOLERANCE, GuardKind, HEIGHT_TOLERANCE, PER_CONTACT, guard_kind};
use super::result::{ContactEvent, ContactEventKind, Impact, IntegratorStats, SimError};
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
            let mut landing = [0usize; 32];
            let n = landing_with(sw, c, t, &mut landing, events);
            touchdown(run, sw, &landing[..n], t, had_flight)?;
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

/// The feet that land with foot `c` at `t`, `c` first, into `landing` (how many): any other
/// armed foot at the ground here, to the tolerance the event was located to, lands in the same
/// instant and the same impact (a symmetric jump lands both feet at once): its own guard has
/// no crossing left. Their touchdown events are pushed.
fn landing_with(
    sw: &SimWorkspace,
    c: usize,
    t: f64,
    landing: &mut [usize; 32],
    events: &mut Vec<ContactEvent>,
) -> usize {
    landing[0] = c;
    let mut n = 1;
    for k in 0..sw.armed.len() {
        let down = sw.armed[k] && sw.rw.contact_height[k] <= HEIGHT_TOLERANCE;
        if k != c && sw.modes.mode(k) == FootMode::Airborne && down {
            events.push(ContactEvent {
                time: t,
                contact: k,
                kind: ContactEventKind::Touchdown,
            });
            landing[n] = k;
            n += 1;
        }
    }
    n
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
    let mut tried = 0u32;
    for _ in 0..=3 * nc {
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
        if !changed && !resolve_starting_slides(run, sw, t, &mut tried, events, stats)? {
            return Ok(());
        }
    }
    Err(SimError::Scenario(format!(
        "contact modes did not settle at t = {t:.6} s (friction μ = {})",
        run.mu
    )))
}

/// Coulomb's law for a foot that starts to slide along `d` (friction along −d): its slip
/// acceleration along `d` must not be negative, or friction would push the foot the way it
/// moves and feed energy in (the normal force then grows without bound, a Painlevé-type
/// runaway). A foot not yet moving along `d` (slip speed ≤ 0; one that slides on is met by the
/// stick guard when its speed comes down to 0) for which `d` fails is turned to −d; if that
/// fails too — it can neither stick (the settling found it outside the cone) nor slide — it
/// lifts off when its normal acceleration without a ground force is not negative (the
/// Painlevé indeterminacy's separating solution), else it keeps `d`. Each foot is tried once
/// per settling (`tried`, a bit mask). Needs the state evaluated; whether any foot changed
/// (then the state must be evaluated again).
fn resolve_starting_slides(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    tried: &mut u32,
    events: &mut Vec<ContactEvent>,
    stats: &mut IntegratorStats,
) -> Result<bool, SimError> {
    for c in 0..sw.armed.len() {
        let FootMode::Sliding { direction } = sw.modes.mode(c) else {
            continue;
        };
        if *tried & (1 << c) != 0 || sw.rw.contact_velocity[c].dot(&direction) > 0.0 {
            continue;
        }
        *tried |= 1 << c;
        if foot_acceleration(run, sw, c).dot(&direction) >= 0.0 {
            continue;
        }
        sw.modes.set(c, FootMode::Sliding { direction: -direction });
        eval_state(run, sw, t, stats)?;
        if foot_acceleration(run, sw, c).dot(&direction) <= 0.0 {
            return Ok(true);
        }
        sw.modes.set(c, FootMode::Airborne);
        eval_state(run, sw, t, stats)?;
        if foot_acceleration(run, sw, c).z >= 0.0 {
            events.push(ContactEvent {
                time: t,
                contact: c,
                kind: ContactEventKind::Liftoff,
            });
        } else {
            sw.modes.set(c, FootMode::Sliding { direction });
        }
        return Ok(true);
    }
    Ok(false)
}

/// World acceleration of contact `c` in the last evaluation (its state and accelerations),
/// m/s² (overwrites the workspace's link accelerations, which no other by-product uses).
fn foot_acceleration(run: &Run, sw: &mut SimWorkspace, c: usize) -> Vector3<f64> {
    let model = &run.robot.model;
    let l = run.layout;
    let qdd = &sw.f0[l.v()..l.v() + l.nv];
    let rw = &mut sw.rw;
    crate::multibody::forward_acceleration(model, &mut rw.ws, &rw.config, &rw.v, qdd);
    let contact = &model.contacts[c];
    let link = contact.link;
    crate::multibody::point_acceleration(
        &rw.ws.pose[link],
        &rw.ws.twist[link],
        &rw.ws.accel[link],
        &contact.point,
    )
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

/// Touchdown of the feet `landing` (a prepared job has at most 32 contacts) in one perfectly
/// plastic impact that sticks them; under Coulomb friction every foot whose impulse leaves the
/// cone is switched to sliding against its own horizontal velocity before the impact, and the
/// impact is solved again with its tangential impulse μ times the normal one. Each foot's impact
/// is recorded in `sw.impacts`; the kinetic energy the impact took is shared among the feet in
/// proportion to their normal impulses.
fn touchdown(run: &Run, sw: &mut SimWorkspace, landing: &[usize], t: f64, after_flight: bool) -> Result<(), SimError> {
    let layout = run.layout;
    let v_range = layout.v()..layout.v() + layout.nv;
    let mut v_before = [Vector3::zeros(); 32];
    for &c in landing {
        v_before[c] = sw.rw.contact_velocity[c];
    }
    let energy_before = kinetic_energy(run, sw);
    sw.y_try[v_range.clone()].copy_from_slice(&sw.y[v_range.clone()]);
    for &c in landing {
        sw.armed[c] = false;
        sw.anchor[c] = sw.rw.contact_position[c];
        sw.modes.set(c, FootMode::Stuck);
    }
    impact(run, sw, t)?;
    // Each round slides the landing feet left outside the cone, until none is.
    for _ in 0..landing.len() {
        let mut switched = false;
        for &c in landing {
            let p = impulse_on(run, sw, c);
            if run.coulomb && sw.modes.mode(c) == FootMode::Stuck && p.x.hypot(p.y) > run.mu * p.z {
                let vt = Vector3::new(v_before[c].x, v_before[c].y, 0.0);
                let direction = if vt.norm() > 0.0 {
                    vt.normalize()
                } else {
                    Vector3::new(-p.x, -p.y, 0.0).normalize()
                };
                sw.modes.set(c, FootMode::Sliding { direction });
                switched = true;
            }
        }
        if !switched {
            break;
        }
        sw.y[v_range.clone()].copy_from_slice(&sw.y_try[v_range.clone()]);
        impact(run, sw, t)?;
    }
    let energy_lost = energy_before - kinetic_energy(run, sw);
    let normal: f64 = landing.iter().map(|&c| impulse_on(run, sw, c).z).sum();
    for &c in landing {
        let p = impulse_on(run, sw, c);
        sw.impacts.push(Impact {
            time: t,
            contact: c,
            normal_impulse: p.z,
            tangential_impulse: p.x.hypot(p.y),
            energy_lost: if normal > 0.0 {
                energy_lost * p.z / normal
            } else {
                energy_lost / landing.len() as f64
            },
            sliding: matches!(sw.modes.mode(c), FootMode::Sliding { .. }),
            after_flight,
        });
    }
    Ok(())
}

/// The ground's impulse on contact `c` in the impact just solved, N·s (a prepared job has at
/// most 32 contacts).
fn impulse_on(run: &Run, sw: &SimWorkspace, c: usize) -> Vector3<f64> {
    let mut impulse = [Vector3::zeros(); 32];
    let n = sw.anchor.len();
    crate::multibody::ground_forces(
        &run.robot.model,
        &sw.rw.ws,
        sw.modes.stuck(),
        sw.modes.sliding(),
        &mut impulse[..n],
    );
    impulse[c]
}

/// Kinetic energy of the robot in the state `sw.y`, J (thesis Eq. 4.21 twists).
fn kinetic_energy(run: &Run, sw: &mut SimWorkspace) -> f64 {
    let layout = run.layout;
    let model = &run.robot.model;
    let SimWorkspace { rw, y, .. } = sw;
    layout.configuration(y, &mut rw.config);
    crate::multibody::forward_velocity(model, &mut rw.ws, &rw.config, &y[layout.v()..layout.v() + layout.nv]);
    crate::multibody::kinetic_energy(model, &rw.ws)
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
    .map_err(|cause| SimError::Dynamics { time: t, cause })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::scenario::{EndCondition, Friction};
    use crate::sim::events::locate_event;
    use crate::sim::result::ContactEventKind;
    use crate::sim::run::fixture::{job, kinetic, start};

    /// Whether guard `g` is the normal guard of a foot that is on the ground (`on`) or not.
    fn normal_guard(sw: &SimWorkspace, g: usize, on: bool) -> bool {
        matches!(guard_kind(g, sw.armed.len()), GuardKind::Normal(c) if sw.modes.on_ground(c) == on)
    }

    #[test]
    fn liftoff_takes_off_exactly_the_feet_whose_normal_force_reached_zero() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let (taken, g) = d.advance_to(&run, &mut sw, |sw, g| normal_guard(sw, g, true));
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        let before = sw.modes.ground_mask();
        let force: Vec<f64> = sw.rw.contact_force.iter().map(|f| f.z).collect();
        let n_events = d.events.len();
        assert_eq!(d.accept(&run, &mut sw, hs, Some(g)), Some(Switched::Modes));
        let lifted: Vec<usize> = d.events[n_events..]
            .iter()
            .inspect(|e| assert_eq!((e.kind, e.time), (ContactEventKind::Liftoff, d.t)))
            .map(|e| e.contact)
            .collect();
        assert!(
            lifted.contains(&(g / PER_CONTACT)),
            "the foot whose guard crossed lifts off"
        );
        let level = force[g / PER_CONTACT].max(0.0) + 1e-6 * run.weight;
        for (c, f) in force.iter().enumerate() {
            let expect = before & (1 << c) != 0 && *f <= level;
            assert_eq!(lifted.contains(&c), expect, "foot {c} at {f} N");
            assert_eq!(sw.modes.on_ground(c), before & (1 << c) != 0 && !expect);
        }
        // The default jump is symmetric: both feet leave together.
        assert!(sw.modes.in_flight() && lifted.len() == 2);
    }

    #[test]
    fn settle_releases_every_foot_left_pulling_on_the_ground() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let (taken, g) = d.advance_to(&run, &mut sw, |sw, g| normal_guard(sw, g, true));
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        d.accept(&run, &mut sw, hs, None); // at the event, modes not yet switched
        let pulling: Vec<bool> = sw
            .rw
            .contact_force
            .iter()
            .map(|f| f.z <= RELEASE_FRACTION * run.weight)
            .collect();
        assert!(pulling[g / PER_CONTACT], "the located foot no longer presses");
        let mut events = Vec::new();
        settle(&run, &mut sw, d.t, &mut events, &mut d.stats).unwrap();
        for (c, p) in pulling.iter().enumerate() {
            assert_eq!(sw.modes.on_ground(c), !p, "foot {c}");
        }
        assert!(events.iter().all(|e| e.kind == ContactEventKind::Liftoff));
        assert_eq!(events.len(), pulling.iter().filter(|p| **p).count());
        // Settled: every foot still down presses on the ground.
        for c in (0..sw.armed.len()).filter(|&c| sw.modes.on_ground(c)) {
            assert!(sw.rw.contact_force[c].z > RELEASE_FRACTION * run.weight);
        }
    }

    #[test]
    fn a_touchdown_impact_stops_the_foot_and_never_adds_energy() {
        let job = job(|s| s.end = EndCondition::TimeLimit);
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let (taken, g) = d.advance_to(&run, &mut sw, |sw, g| normal_guard(sw, g, false));
        let c = g / PER_CONTACT;
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        let (y_before, v_before) = (sw.y_new.clone(), sw.rw.contact_velocity[c]);
        assert!(v_before.z < -0.1, "the foot lands at {} m/s", v_before.z);
        let n_events = d.events.len();
        d.accept(&run, &mut sw, hs, Some(g));
        let first = d.events[n_events];
        assert_eq!(
            (first.kind, first.contact, first.time),
            (ContactEventKind::Touchdown, c, d.t)
        );
        assert!(sw.modes.on_ground(c) && !sw.armed[c]);
        let v = sw.rw.contact_velocity[c];
        assert!(v.z.abs() < 1e-9, "normal velocity {} m/s after the impact", v.z);
        if sw.modes.mode(c) == FootMode::Stuck {
            assert!(v.norm() < 1e-9, "a stuck foot is at rest: {v}");
            assert_eq!(sw.anchor[c], sw.rw.contact_position[c]);
        }
        // Only velocities jump: the configuration and the air are those before the impact.
        let l = run.layout;
        assert_eq!(sw.y[..l.v()], y_before[..l.v()]);
        assert_eq!(sw.y[l.muscles()..], y_before[l.muscles()..]);
        let (e0, e1) = (kinetic(&run, &y_before), kinetic(&run, &sw.y));
        assert!(e1 <= e0 + 1e-12 && e1 < e0, "kinetic energy {e0} J → {e1} J");
    }

    #[test]
    fn every_touchdown_takes_kinetic_energy_and_a_symmetric_landing_lands_both_feet_at_once() {
        // The default jump run on past its apex: it comes down on both feet at once.
        let job = job(|s| {
            s.end = EndCondition::TimeLimit;
            s.time_limit = 1.2;
        });
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let mut landings = Vec::new();
        while d.t < run.scenario.time_limit - 1e-9 && !d.metrics.fallen(&run, &sw) {
            let taken = d.try_step(&run, &mut sw);
            let Some(c) = crate::sim::events::first_crossing(&run, &sw, d.had_flight) else {
                d.accept(&run, &mut sw, taken, None);
                continue;
            };
            let hs = locate_event(&run, &mut sw, d.t, taken, c.guard, &mut d.stats).unwrap();
            let lands = normal_guard(&sw, c.guard, false);
            let (e0, before) = (kinetic(&run, &sw.y_new), sw.impacts.len());
            d.accept(&run, &mut sw, hs, Some(c.guard));
            if !lands {
                continue;
            }
            let e1 = kinetic(&run, &sw.y);
            let new = &sw.impacts[before..];
            let lost: f64 = new.iter().map(|i| i.energy_lost).sum();
            assert!(e1 < e0, "kinetic energy {e0} J → {e1} J at {} s", d.t);
            assert!((e0 - e1 - lost).abs() <= 1e-9 * e0, "lost {lost} J of {e0} → {e1} J");
            for i in new {
                assert!(i.energy_lost >= 0.0 && i.normal_impulse > 0.0, "{i:?}");
                assert!(
                    i.tangential_impulse <= run.mu * i.normal_impulse * (1.0 + 1e-9),
                    "{i:?}"
                );
            }
            landings.push(new.to_vec());
        }
        assert!(!landings.is_empty(), "no touchdown in {} s", d.t);
        let first = &landings[0];
        assert_eq!(first.len(), 2, "both feet land together: {first:?}");
        assert!(first.iter().all(|i| i.after_flight && i.time == first[0].time));
        let pair = (first[0].contact, first[1].contact);
        assert!(pair == (0, 1) || pair == (1, 0), "{pair:?}");
        // Mirror symmetry: both feet in one impact take equal impulses and energy shares.
        let (a, b) = (&first[0], &first[1]);
        assert!(
            (a.normal_impulse - b.normal_impulse).abs() <= 1e-9 * a.normal_impulse,
            "{a:?} {b:?}"
        );
        assert!((a.tangential_impulse - b.tangential_impulse).abs() <= 1e-9 * a.normal_impulse);
        assert!((a.energy_lost - b.energy_lost).abs() <= 1e-9 * a.energy_lost);
    }

    #[test]
    fn start_modes_slide_frictionless_feet_against_their_stick_force_and_keep_pinned_feet() {
        // The stuck feet's forces at the start, from the pinned run.
        let pinned = job(|s| s.friction = Friction::Pinned);
        let mut sw = SimWorkspace::new(&pinned.robot);
        let (_, d) = start(&pinned, &mut sw);
        assert!(d.events.is_empty() && sw.modes.stuck() == [0, 1]);
        for c in 0..2 {
            assert_eq!(sw.anchor[c], sw.rw.contact_position[c]);
        }
        let stick: Vec<Vector3<f64>> = sw
            .rw
            .contact_force
            .iter()
            .map(|f| Vector3::new(f.x, f.y, 0.0))
            .collect();
        let job0 = job(|s| s.friction = Friction::Coulomb(0.0));
        let mut sw = SimWorkspace::new(&job0.robot);
        let (_, d) = start(&job0, &mut sw);
        assert_eq!(d.events.len(), 2);
        assert!(
            d.events
                .iter()
                .all(|e| e.kind == ContactEventKind::SlipStart && e.time == 0.0)
        );
        let dirs: Vec<Vector3<f64>> = (0..2)
            .map(|c| match sw.modes.mode(c) {
                FootMode::Sliding { direction } => direction,
                m => panic!("foot {c} is {m:?}"),
            })
            .collect();
        for (c, d) in dirs.iter().enumerate() {
            assert!((d.norm() - 1.0).abs() < 1e-12 && d.z == 0.0, "foot {c}: {d}");
            // Against the tangential force that held it: the way it goes once that is gone.
            assert!(stick[c].norm() > 1e-6, "foot {c} was held by {} N", stick[c].norm());
            assert!(
                (d + stick[c].normalize()).norm() < 1e-9,
                "foot {c}: {d} against {}",
                stick[c]
            );
        }
        assert!((dirs[0] + dirs[1]).norm() < 1e-9, "mirror-symmetric: {dirs:?}");
    }

    #[test]
    fn a_slip_starts_at_the_cone_against_the_tangential_force() {
        // Closed valves at the reference's μ = 0.9: the sagging crouch slips.
        let job = job(|s| {
            s.valves.clear();
            s.end = EndCondition::TimeLimit;
            s.time_limit = 3.0;
        });
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let nc = sw.armed.len();
        let (taken, g) = d.advance_to(
            &run,
            &mut sw,
            |sw, g| matches!(guard_kind(g, nc), GuardKind::Friction(c) if sw.modes.mode(c) == FootMode::Stuck),
        );
        let c = g / PER_CONTACT;
        let hs = locate_event(&run, &mut sw, d.t, taken, g, &mut d.stats).unwrap();
        let f = sw.rw.contact_force[c];
        let margin = run.mu * f.z - f.x.hypot(f.y);
        // Located within the force tolerance (5e-5 of the weight) past the cone's edge.
        let tol = (5e-5 + 2.0 * CONE_TOLERANCE) * run.weight;
        assert!(margin <= 0.0 && margin.abs() < tol, "cone margin {margin} N");
        d.accept(&run, &mut sw, hs, Some(g));
        let FootMode::Sliding { direction } = sw.modes.mode(c) else {
            panic!("foot {c} is {:?}", sw.modes.mode(c))
        };
        let against = Vector3::new(-f.x, -f.y, 0.0).normalize();
        assert!((direction - against).norm() < 1e-12, "{direction} against {against}");
        assert!(
            d.events
                .iter()
                .any(|e| e.kind == ContactEventKind::SlipStart && e.contact == c)
        );
    }
}
