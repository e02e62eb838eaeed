//! The jump simulator against physics: conservation in flight, air conservation, contact
//! guards, symmetry, monotonicity in pressure and convergence in the step size.

use approx::assert_relative_eq;
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::multibody::{forward_velocity, kinetic_energy, potential_energy};
use pamkit::pneumatics::{ValveAction, ValveEvent, ValveSchedule};
use pamkit::sim::*;

fn robot() -> Robot {
    Robot::jumping_robot().expect("built-in robot")
}

fn joints(r: &Robot) -> Vec<String> {
    r.actuation.actuators.iter().map(|a| a.name.clone()).collect()
}

fn default_scenario(r: &Robot) -> Scenario {
    let j = joints(r);
    let names: Vec<&str> = j.iter().map(String::as_str).collect();
    Scenario::default_jump(&names)
}

fn run(job: &PreparedJump, record: bool) -> JumpResult {
    let mut sw = SimWorkspace::new(&job.robot);
    simulate(job, &mut sw, record).expect("simulation runs")
}

fn total_energy(robot: &Robot, rw: &mut RobotWorkspace, y: &[f64]) -> f64 {
    let l = rw.layout;
    l.configuration(y, &mut rw.config);
    let v = y[l.v()..l.v() + l.nv].to_vec();
    let config = rw.config.clone();
    forward_velocity(&robot.model, &mut rw.ws, &config, &v);
    kinetic_energy(&robot.model, &rw.ws) + potential_energy(&robot.model, &rw.ws)
}

#[test]
fn default_jump_lifts_off_and_flies() {
    let r = robot();
    let job = prepare(&r, &default_scenario(&r)).unwrap();
    let res = run(&job, false);
    assert_eq!(res.end, EndReason::Apex);
    let lifts: Vec<_> = res
        .events
        .iter()
        .filter(|e| e.kind == ContactEventKind::Liftoff)
        .collect();
    assert_eq!(lifts.len(), 2, "both feet lift off: {:?}", res.events);
    assert!(res.jump_height > 0.05, "jump height {}", res.jump_height);
    assert!(res.apex_time.unwrap() > lifts[0].time);
    // The pinned feet stay put: constraints on accelerations drift only by integration error.
    assert!(res.max_contact_drift < 1e-5, "feet drifted {} m", res.max_contact_drift);
    // Peak centre-of-mass power (at accepted steps) against the 1 kHz trajectory's.
    let rec = run(&job, true);
    let mut rw = RobotWorkspace::new(&job.robot);
    let sampled = rec
        .samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).unwrap().com_power)
        .fold(f64::MIN, f64::max);
    assert!(
        res.peak_com_power > 0.5 * sampled && res.peak_com_power < 1.05 * sampled,
        "{} W vs {sampled} W",
        res.peak_com_power
    );
}

#[test]
fn free_flight_conserves_energy_and_follows_a_parabola() {
    let full = robot();
    let mut actuation = full.actuation.clone();
    actuation.actuators.clear(); // no muscles, springs or damping: only gravity acts
    let r = Robot::new(full.model.clone(), actuation).unwrap();
    let mut sc = default_scenario(&r);
    sc.valves.clear();
    sc.end = EndCondition::TimeLimit;
    sc.time_limit = 0.4;
    sc.integrator = IntegratorChoice::Dopri5 {
        rtol: 1e-9,
        max_step: 0.005,
    };
    let mut job = prepare(&r, &sc).unwrap();
    job.start_held = 0;
    let l = pamkit::model::StateLayout::new(&job.robot.model, 0);
    job.y0[2] += 1.0; // well above the ground
    let v0 = [0.3, 1.2, -0.4, 0.5, 0.1, 2.0, 1.0, -2.0, 1.5, 0.7];
    job.y0[l.v()..l.v() + 10].copy_from_slice(&v0);
    let res = run(&job, true);
    assert!(res.events.is_empty());
    let mut rw = RobotWorkspace::new(&job.robot);
    let e0 = total_energy(&job.robot, &mut rw, &res.samples[0].y);
    let mut com_v0 = None;
    for s in &res.samples {
        let e = total_energy(&job.robot, &mut rw, &s.y);
        assert!(
            (e - e0).abs() < 1e-6 * e0.abs().max(1.0),
            "energy drift {} J at {} s",
            e - e0,
            s.time
        );
        let o = observe(&job.robot, &mut rw, s, &job.scenario).unwrap();
        let (_, vc) = o.com;
        let v0c = *com_v0.get_or_insert(vc);
        // Horizontal velocity constant, vertical falls at g.
        assert!((vc.x - v0c.x).abs() < 1e-6 && (vc.y - v0c.y).abs() < 1e-6);
        assert!(
            (vc.z - (v0c.z - 9.81 * s.time)).abs() < 1e-6,
            "t {}: vz {}",
            s.time,
            vc.z
        );
    }
}

#[test]
fn air_is_conserved_through_inflate_seal_and_vent() {
    let r = robot();
    let mut sc = default_scenario(&r);
    let sched = ValveSchedule::new(vec![
        ValveEvent {
            time: 0.0,
            action: ValveAction::Inflate,
        },
        ValveEvent {
            time: 0.12,
            action: ValveAction::Seal,
        },
        ValveEvent {
            time: 0.2,
            action: ValveAction::Vent,
        },
    ])
    .unwrap();
    for v in &mut sc.valves {
        v.1 = sched.clone();
    }
    sc.end = EndCondition::TimeLimit;
    sc.time_limit = 0.35;
    let res = run(&prepare(&r, &sc).unwrap(), false);
    let (a0, a1) = res.air_mass;
    assert_relative_eq!(a0, a1, max_relative = 1e-10);
    assert!(res.air_used > 0.0);
}

#[test]
fn closed_valves_never_lift_off_and_the_robot_settles() {
    let r = robot();
    let mut sc = default_scenario(&r);
    sc.valves.clear();
    sc.end = EndCondition::TimeLimit;
    sc.time_limit = 6.0;
    sc.friction = Friction::Pinned;
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job, true);
    assert!(res.events.is_empty(), "no liftoff: {:?}", res.events);
    assert_eq!(res.end, EndReason::TimeLimit);
    // Sealed muscles act as air springs: the crouch sags and its motion dies out.
    let mut rw = RobotWorkspace::new(&job.robot);
    // Kinetic energy: total_energy leaves the sample's kinematics in the workspace.
    let ke = |s: &Sample, rw: &mut RobotWorkspace| {
        total_energy(&job.robot, rw, &s.y) - potential_energy(&job.robot.model, &rw.ws)
    };
    // Peak kinetic energy per second: the bounce on the air springs dies out under damping.
    let peak = |a: f64, b: f64, rw: &mut RobotWorkspace| {
        res.samples
            .iter()
            .filter(|s| s.time >= a && s.time < b)
            .map(|s| ke(s, rw))
            .fold(0.0, f64::max)
    };
    let mut last = peak(0.0, 1.0, &mut rw);
    assert!(last > 0.1, "the unpowered crouch sags at first");
    let first = last;
    for k in 1..6 {
        let p = peak(k as f64, k as f64 + 1.0, &mut rw);
        assert!(
            p < last * 1.05,
            "peak kinetic energy must not grow: {p} J after {last} J"
        );
        last = p;
    }
    assert!(
        last < 0.7 * first,
        "motion decays: first second {first} J, last {last} J"
    );
    let lowest = res.samples.iter().map(|s| s.y[2]).fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.1, "the torso never falls to the ground (lowest {lowest} m)");
    // With the reference's μ = 0.9 the sagging crouch needs more friction than the ground
    // gives: the feet slide apart symmetrically and the robot sits down.
    sc.friction = Friction::Coulomb(DEFAULT_FRICTION);
    let res = run(&prepare(&r, &sc).unwrap(), false);
    assert!(
        res.events.iter().all(|e| e.kind == ContactEventKind::SlipStart),
        "{:?}",
        res.events
    );
    assert_eq!(res.end, EndReason::Fell);
    let (a, b) = (res.feet[0], res.feet[1]);
    assert!(a.slip_distance > 0.05 && (a.slip_distance - b.slip_distance).abs() < 1e-9);
}

#[test]
fn liftoff_is_at_zero_normal_force_and_not_before() {
    let r = robot();
    let sc = default_scenario(&r);
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job, true);
    let t_lift = res
        .events
        .iter()
        .find(|e| e.kind == ContactEventKind::Liftoff)
        .unwrap()
        .time;
    let mut rw = RobotWorkspace::new(&job.robot);
    let weight = job.robot.model.total_mass() * 9.81;
    for s in res.samples.iter().filter(|s| s.time < t_lift) {
        let o = observe(&job.robot, &mut rw, s, &job.scenario).unwrap();
        for f in &o.contact_force {
            assert!(f.z > 0.0, "normal force {} N at {} s before liftoff", f.z, s.time);
        }
    }
    // Stopping just before the located time: still on the ground, normal force nearly zero.
    let mut before = sc.clone();
    before.end = EndCondition::TimeLimit;
    before.time_limit = t_lift - 2e-4;
    let b = run(&prepare(&r, &before).unwrap(), true);
    assert!(b.events.iter().all(|e| e.kind != ContactEventKind::Liftoff));
    let o = observe(&job.robot, &mut rw, b.samples.last().unwrap(), &job.scenario).unwrap();
    for f in &o.contact_force {
        assert!(
            f.z > 0.0 && f.z < 0.05 * weight,
            "normal force {} N just before liftoff",
            f.z
        );
    }
}

#[test]
fn symmetric_schedules_give_symmetric_motion() {
    let r = robot();
    let job = prepare(&r, &default_scenario(&r)).unwrap();
    let res = run(&job, true);
    let m = &job.robot.model;
    let q = |n: &str| m.q_index[m.joint_index(n).unwrap()].unwrap() + 7;
    for s in &res.samples {
        assert!(
            (s.y[q("knee_r")] - s.y[q("knee_l")]).abs() < 1e-7,
            "knees at {} s",
            s.time
        );
        assert!((s.y[q("hip_r")] - s.y[q("hip_l")]).abs() < 1e-7, "hips at {} s", s.time);
        assert!(s.y[0].abs() < 1e-7, "torso stays centred (x = {})", s.y[0]);
    }
}

#[test]
fn higher_source_pressure_never_jumps_lower() {
    let r = robot();
    let mut last = f64::NEG_INFINITY;
    for psi in [45.0, 55.0, 65.0, 75.0, 85.0] {
        let mut sc = default_scenario(&r);
        sc.source_pressure = Some(psi * 6894.757293168361 + 101_325.0);
        let res = run(&prepare(&r, &sc).unwrap(), false);
        let h = if res.apex_time.is_some() {
            res.jump_height
        } else {
            f64::NEG_INFINITY
        };
        assert!(h >= last, "{psi} psi jumps {h} m, lower than {last} m");
        last = h;
    }
    assert!(last > 0.0);
}

#[test]
fn halving_the_step_changes_the_jump_by_under_half_a_percent() {
    let r = robot();
    let mut sc = default_scenario(&r);
    let height = |sc: &Scenario| run(&prepare(&r, sc).unwrap(), false).jump_height;
    sc.integrator = IntegratorChoice::Rk4 { step: 5e-4 };
    let a = height(&sc);
    sc.integrator = IntegratorChoice::Rk4 { step: 2.5e-4 };
    let b = height(&sc);
    assert!((a - b).abs() < 0.005 * b.abs(), "RK4: {a} vs {b}");
    // The default adaptive setting against a tolerance 1000 times tighter.
    let d = height(&default_scenario(&r));
    sc.integrator = IntegratorChoice::Dopri5 {
        rtol: 1e-8,
        max_step: 0.005,
    };
    let e = height(&sc);
    assert!((d - e).abs() < 0.005 * e.abs(), "dopri5: {d} vs {e}");
    assert!((b - e).abs() < 0.005 * e.abs(), "RK4 and dopri5 agree: {b} vs {e}");
}

#[test]
fn a_reused_workspace_gives_bit_identical_results() {
    let r = robot();
    let a = prepare(&r, &default_scenario(&r)).unwrap();
    let mut sc = default_scenario(&r);
    sc.source_pressure = Some(3e5);
    let b = prepare(&r, &sc).unwrap();
    let mut sw = SimWorkspace::new(&a.robot);
    let first = simulate(&a, &mut sw, false).unwrap();
    simulate(&b, &mut sw, false).unwrap();
    let again = simulate(&a, &mut sw, false).unwrap();
    assert_eq!(first, again);
}

/// Two hops with Coulomb feet (`models/double_hop.toml`: a short push, a landing, a vent that
/// lets the robot sink and a second inflation) give two flights, each from the last foot's liftoff to the next
/// touchdown, with its highest root height between them; the second flight's top is that of
/// the recorded root height to the interpolation's accuracy, and a run stopped at the apex has
/// the first flight's height as its jump height.
#[test]
fn a_double_hop_reports_both_flights_with_their_tops() {
    let r = robot();
    let file = pamkit::description::scenario::parse_scenario(
        include_str!("../../../models/double_hop.toml"),
        "double_hop.toml",
    )
    .unwrap();
    let mut sc = file.scenario;
    let names = joints(&r);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    sc.valves = pamkit::description::scenario::resolve_valves(&file.valves, &names).unwrap();
    sc.output_interval = 1e-4;
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job, true);
    assert_eq!(res.flights.len(), 2, "{:?}", res.flights);
    let times = |kind| -> Vec<f64> { res.events.iter().filter(|e| e.kind == kind).map(|e| e.time).collect() };
    let (liftoffs, touchdowns) = (times(ContactEventKind::Liftoff), times(ContactEventKind::Touchdown));
    let mut previous_touchdown = 0.0;
    for f in &res.flights {
        let down = f.touchdown.expect("each flight lands");
        // The last liftoff before the flight, the first touchdown after it.
        assert!(liftoffs.contains(&f.liftoff) && touchdowns.contains(&down), "{f:?}");
        assert!(
            !liftoffs.iter().any(|&t| t > f.liftoff && t < down),
            "{f:?} {liftoffs:?}"
        );
        assert!(
            f.liftoff > previous_touchdown && f.liftoff < f.apex_time && f.apex_time < down,
            "{f:?}"
        );
        previous_touchdown = down;
        // The top against the recorded root heights of the flight (every 0.1 ms).
        let sampled = res
            .samples
            .iter()
            .filter(|s| s.time >= f.liftoff && s.time <= down)
            .map(|s| s.y[2])
            .fold(f64::NEG_INFINITY, f64::max)
            - r.standing_height;
        assert!(
            f.apex_height >= sampled - 1e-12 && f.apex_height - sampled < 1e-7,
            "{f:?}: recorded top {sampled} m"
        );
        let [x, y] = f.travel.unwrap();
        assert!(
            x.abs() < 1e-9 && y.abs() < 1e-9,
            "a symmetric hop stays in place: {x} {y}"
        );
    }
    let first = res.flights[0].apex_height;
    assert!(res.jump_height >= first && res.jump_height >= res.flights[1].apex_height);
    let mut at_apex = sc.clone();
    at_apex.end = EndCondition::Apex;
    let apex = run(&prepare(&r, &at_apex).unwrap(), false);
    assert_eq!(apex.flights.len(), 1);
    assert!(
        (apex.jump_height - first).abs() < 1e-6,
        "{} vs {first}",
        apex.jump_height
    );
    assert!((apex.flights[0].apex_height - first).abs() < 1e-6);
}
