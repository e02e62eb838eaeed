//! Coulomb ground contact with stick–slip, and the antagonistic springs engaging at fixed joint
//! angles, against physics: momentum with frictionless feet, friction never adding energy,
//! the friction cone while stuck, the slip instant, the pinned limit of large μ, and the
//! springs' slack push and energy bound in flight.

use pamkit::model::{Robot, RobotWorkspace};
use pamkit::multibody::{com_velocity, forward_velocity, kinetic_energy, potential_energy};
use pamkit::pneumatics::ValveSchedule;
use pamkit::sim::*;

fn robot() -> Robot {
    Robot::jumping_robot().expect("built-in robot")
}

fn default_scenario(r: &Robot) -> Scenario {
    let names: Vec<&str> = r.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    Scenario::default_jump(&names)
}

fn run(job: &PreparedJump) -> JumpResult {
    simulate(job, &mut SimWorkspace::new(&job.robot), true).expect("simulation runs")
}

fn observations(job: &PreparedJump, res: &JumpResult) -> Vec<Observation> {
    let mut rw = RobotWorkspace::new(&job.robot);
    res.samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).expect("observable"))
        .collect()
}

/// Kinetic, potential and centre-of-mass kinetic energy of a sample, J.
fn energies(robot: &Robot, rw: &mut RobotWorkspace, y: &[f64]) -> (f64, f64, f64) {
    let l = rw.layout;
    l.configuration(y, &mut rw.config);
    let v = y[l.v()..l.v() + l.nv].to_vec();
    let config = rw.config.clone();
    forward_velocity(&robot.model, &mut rw.ws, &config, &v);
    let vc = com_velocity(&robot.model, &rw.ws);
    (
        kinetic_energy(&robot.model, &rw.ws),
        potential_energy(&robot.model, &rw.ws),
        0.5 * robot.model.total_mass() * vc.norm_squared(),
    )
}

fn first_liftoff(res: &JumpResult) -> f64 {
    res.liftoff_time().expect("the jump lifts off")
}

#[test]
fn frictionless_feet_slide_apart_symmetrically_and_keep_zero_horizontal_momentum() {
    let r = robot();
    let mut sc = default_scenario(&r);
    sc.friction = Friction::Coulomb(0.0);
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job);
    let obs = observations(&job, &res);
    let t_lift = first_liftoff(&res);
    let (x_r0, x_l0) = (obs[0].contact_position[0].x, obs[0].contact_position[1].x);
    let mut spread = 0.0_f64;
    for o in &obs {
        // No horizontal force on the robot: its centre of mass keeps zero horizontal velocity.
        assert!(o.com.1.x.abs() < 1e-9, "t {}: com vx {}", o.time, o.com.1.x);
        for f in &o.contact_force {
            assert_eq!(f.x, 0.0, "t {}: frictionless ground pushes sideways", o.time);
        }
        if o.time < t_lift {
            let (xr, xl) = (o.contact_position[0].x, o.contact_position[1].x);
            assert!((xr + xl).abs() < 1e-9, "t {}: feet at {xr} and {xl}", o.time);
            spread = spread.max((xr - x_r0).abs()).max((xl - x_l0).abs());
        }
    }
    assert!(spread > 1e-3, "the feet slid {spread} m");
    let slid = &res.feet;
    assert!((slid[0].slip_distance - slid[1].slip_distance).abs() < 1e-9);
    assert!(slid[0].slip_distance > 1e-3);
}

#[test]
fn frictionless_feet_keep_zero_horizontal_momentum_under_an_asymmetric_push() {
    let r = robot();
    let mut sc = default_scenario(&r);
    sc.friction = Friction::Coulomb(0.0);
    // Only the right leg inflates, the left knee late: no symmetry to hide behind.
    for (joint, v) in &mut sc.valves {
        *v = match joint.as_str() {
            "knee_r" | "hip_r" => ValveSchedule::window(0.0, 0.15).unwrap(),
            "knee_l" => ValveSchedule::window(0.05, 0.1).unwrap(),
            _ => ValveSchedule::default(),
        };
    }
    sc.end = EndCondition::TimeLimit;
    sc.time_limit = 0.3;
    sc.integrator = IntegratorChoice::Dopri5 {
        rtol: 1e-9,
        max_step: 2e-4,
    };
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job);
    let obs = observations(&job, &res);
    // Momentum is not a linear function of the state, so it holds to the accuracy of the
    // integrator and of the samples' cubic interpolation (hence the short largest step).
    for o in &obs {
        assert!(o.com.1.x.abs() < 1e-10, "t {}: com vx {}", o.time, o.com.1.x);
        assert!(o.contact_force.iter().all(|f| f.x == 0.0 && f.y == 0.0));
    }
    let moved = obs.last().unwrap().com.0.x - obs[0].com.0.x;
    assert!(moved.abs() < 1e-10, "the centre of mass moved {moved} m sideways");
    assert!(res.feet.iter().any(|f| f.slip_distance > 1e-3), "the feet slide");
}

#[test]
fn friction_never_adds_energy() {
    // The bare frame (no muscles, springs or damping) collapsing from the crouch on its feet:
    // normal and sticking forces do no work, sliding friction only removes energy.
    let full = robot();
    let mut actuation = full.actuation.clone();
    actuation.actuators.clear();
    let r = Robot::new(full.model.clone(), actuation).unwrap();
    for mu in [0.0, 0.3, 0.9] {
        let mut sc = default_scenario(&r);
        sc.valves.clear();
        sc.friction = Friction::Coulomb(mu);
        sc.end = EndCondition::TimeLimit;
        sc.time_limit = 0.4;
        sc.integrator = IntegratorChoice::Dopri5 {
            rtol: 1e-9,
            max_step: 0.005,
        };
        let job = prepare(&r, &sc).unwrap();
        let res = run(&job);
        let mut rw = RobotWorkspace::new(&job.robot);
        let e: Vec<f64> = res
            .samples
            .iter()
            .map(|s| {
                let (k, p, _) = energies(&job.robot, &mut rw, &s.y);
                k + p
            })
            .collect();
        let scale = e[0].abs().max(1.0);
        for w in e.windows(2) {
            assert!(w[1] <= w[0] + 1e-7 * scale, "μ {mu}: energy rose {} J", w[1] - w[0]);
        }
        let obs = observations(&job, &res);
        for o in &obs {
            for ((f, v), m) in o.contact_force.iter().zip(&o.contact_velocity).zip(&o.modes) {
                // Power of the friction force on the foot: never positive.
                let power = f.x * v.x + f.y * v.y;
                assert!(
                    power <= 1e-12,
                    "μ {mu} t {}: friction does {power} W on a {m:?} foot",
                    o.time
                );
            }
        }
        let slid: f64 = res.feet.iter().map(|f| f.slip_distance).sum();
        assert!(slid > 1e-3, "μ {mu}: the collapsing frame's feet slide ({slid} m)");
        if mu == 0.0 {
            let drift = (e.last().unwrap() - e[0]).abs();
            assert!(drift < 1e-6 * scale, "frictionless: energy conserved, drift {drift} J");
        } else {
            assert!(e.last().unwrap() < &(e[0] - 1e-4), "μ {mu}: sliding dissipates");
        }
    }
}

#[test]
fn stuck_feet_stay_inside_the_friction_cone() {
    let r = robot();
    // The crouch needs μ ≈ 0.85 at the start: lower coefficients slide from the first instant.
    for mu in [0.3, 0.9, 2.0] {
        let mut sc = default_scenario(&r);
        sc.friction = Friction::Coulomb(mu);
        let job = prepare(&r, &sc).unwrap();
        let res = run(&job);
        let mut stuck_samples = 0;
        for o in observations(&job, &res) {
            for (f, m) in o.contact_force.iter().zip(&o.modes) {
                if *m == FootMode::Stuck {
                    stuck_samples += 1;
                    assert!(
                        f.x.hypot(f.y) <= mu * f.z + 1e-9,
                        "μ {mu} t {}: |F_t| {} > μ F_n {}",
                        o.time,
                        f.x.hypot(f.y),
                        mu * f.z
                    );
                }
            }
        }
        if mu > 0.85 {
            assert!(stuck_samples > 100, "μ {mu}: {stuck_samples} stuck samples");
        }
    }
}

/// Largest difference of root position and joint angles between two runs' common samples, m or rad.
fn largest_difference(a: &JumpResult, b: &JumpResult, nq: usize, until: f64) -> f64 {
    a.samples
        .iter()
        .zip(&b.samples)
        .filter(|(s, _)| s.time <= until)
        .flat_map(|(sa, sb)| (0..3).chain(7..7 + nq).map(move |i| (sa.y[i] - sb.y[i]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn large_friction_equals_pinned_feet() {
    let r = robot();
    let nq = r.model.nq;
    let pair = |sc: &Scenario| {
        let mut pinned = sc.clone();
        pinned.friction = Friction::Pinned;
        let mut coulomb = sc.clone();
        coulomb.friction = Friction::Coulomb(10.0);
        (
            run(&prepare(&r, &pinned).unwrap()),
            run(&prepare(&r, &coulomb).unwrap()),
        )
    };
    // Closed valves: the crouch sags onto its air springs, the feet loaded throughout.
    let mut sag = default_scenario(&r);
    sag.valves.clear();
    sag.end = EndCondition::TimeLimit;
    sag.time_limit = 1.0;
    let (a, b) = pair(&sag);
    assert!(a.friction_demand() < 10.0 && b.events.is_empty(), "{:?}", b.events);
    let d = largest_difference(&a, &b, nq, f64::INFINITY);
    assert!(d < 1e-6, "sag: pinned and μ = 10 differ by {d}");
    // The default jump agrees up to the instant |F_t| reaches 10·F_n just before liftoff; the
    // pinned foot would then need unbounded friction (|F_t| stays finite as F_n → 0).
    let (a, b) = pair(&default_scenario(&r));
    let slip = b
        .events
        .iter()
        .find(|e| e.kind == ContactEventKind::SlipStart)
        .expect("even μ = 10 slips as the normal force vanishes")
        .time;
    assert!(slip > first_liftoff(&a) - 0.01 && slip < first_liftoff(&a));
    // Compare up to the step that holds the slip (at most the 20 ms largest step): the Coulomb
    // run ends that step at the slip, so its samples inside it are interpolated differently.
    let d = largest_difference(&a, &b, nq, slip - 0.02);
    assert!(d < 1e-6, "jump: pinned and μ = 10 differ by {d} before the slip");
}

/// The right leg alone pushes: its foot's tangential force ramps up with the pressure.
fn one_leg_push(r: &Robot, friction: Friction, time_limit: f64) -> Scenario {
    let mut sc = default_scenario(r);
    for (joint, v) in &mut sc.valves {
        if !joint.ends_with("_r") {
            *v = ValveSchedule::default();
        }
    }
    sc.friction = friction;
    sc.end = EndCondition::TimeLimit;
    sc.time_limit = time_limit;
    sc.output_interval = time_limit.min(1e-3);
    sc.integrator = IntegratorChoice::Dopri5 {
        rtol: 1e-10,
        max_step: 0.002,
    };
    sc
}

#[test]
fn a_ramped_sideways_push_starts_sliding_exactly_at_the_cone() {
    let r = robot();
    let mu = 0.3;
    let res = run(&prepare(&r, &one_leg_push(&r, Friction::Coulomb(mu), 0.3)).unwrap());
    let slip = res
        .events
        .iter()
        .find(|e| e.kind == ContactEventKind::SlipStart)
        .expect("a foot slides");
    // Before the slip both runs have stuck feet: find where the pinned run's friction ratio of
    // that foot reaches μ, by bisection on the end time of pinned runs.
    let ratio_at = |t: f64| {
        let mut sc = one_leg_push(&r, Friction::Pinned, t);
        sc.output_interval = t; // samples at 0 and at the end time only
        let job = prepare(&r, &sc).unwrap();
        let res = run(&job);
        let last = observations(&job, &res).pop().unwrap();
        let f = last.contact_force[slip.contact];
        (last.time, f.x.hypot(f.y) / f.z)
    };
    let (mut lo, mut hi) = (0.0, slip.time + 0.01);
    assert!(ratio_at(hi).1 > mu, "the pinned foot must need more than μ later");
    while hi - lo > 1e-8 {
        let mid = 0.5 * (lo + hi);
        let (t, ratio) = ratio_at(mid);
        assert!((t - mid).abs() < 1e-12);
        if ratio < mu {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!(
        (slip.time - lo).abs() < 1e-6,
        "slip located at {} s, the cone is reached at {lo} s",
        slip.time
    );
}

#[test]
fn springs_are_slack_through_the_push_and_bound_the_flight_swing() {
    let r = robot();
    let job = prepare(&r, &default_scenario(&r)).unwrap();
    let res = run(&job);
    let t_lift = first_liftoff(&res);
    let robot = &job.robot;
    let acts = &robot.actuation.actuators;
    let q_of = |s: &Sample, i: usize| s.y[7 + robot.actuator_q[i]];
    // From the crouch to liftoff the spring torque is exactly zero.
    for s in res.samples.iter().filter(|s| s.time <= t_lift) {
        for (i, a) in acts.iter().enumerate() {
            assert_eq!(
                a.loads.spring_torque(q_of(s, i), a.stretch_sign),
                0.0,
                "{} at {} s",
                a.joint,
                s.time
            );
        }
    }
    // In flight the internal energy (kinetic energy about the centre of mass plus the springs')
    // changes only by the muscles' work (damping removes, gravity does no internal work), so
    // each spring's stretch is bounded by the energy at liftoff plus the work put in since.
    let obs = observations(&job, &res);
    let mut rw = RobotWorkspace::new(robot);
    let mut internal = |k: usize| {
        let (ke, _, ke_com) = energies(robot, &mut rw, &res.samples[k].y);
        let springs: f64 = acts
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let q = q_of(&res.samples[k], i);
                let d = if a.loads.spring_engaged(q, a.stretch_sign) {
                    q - a.loads.spring_engage_angle
                } else {
                    0.0
                };
                0.5 * a.loads.spring_stiffness * d * d
            })
            .sum();
        ke - ke_com + springs
    };
    // Power of the muscles (joint torque less damping and spring) at a sample, W.
    let muscle_power = |o: &Observation| -> f64 {
        acts.iter()
            .enumerate()
            .map(|(i, a)| {
                let [q, qd, _, tau] = o.joints[robot.actuator_q[i]];
                (tau + a.loads.damping * qd - a.loads.spring_torque(q, a.stretch_sign)) * qd
            })
            .sum()
    };
    let flight: Vec<usize> = (0..obs.len()).filter(|&k| obs[k].time > t_lift + 1e-3).collect();
    let e0 = internal(flight[0]);
    let (mut work, mut work_in) = (0.0, 0.0);
    let mut deepest = 0.0_f64;
    for w in flight.windows(2) {
        let (a, b) = (&obs[w[0]], &obs[w[1]]);
        let dw = 0.5 * (muscle_power(a) + muscle_power(b)) * (b.time - a.time);
        work += dw;
        work_in += dw.max(0.0);
        let e = internal(w[1]);
        assert!(
            e <= e0 + work + 0.01 * e0,
            "internal energy {e} J above {e0} + {work} J at {} s",
            b.time
        );
        for (i, a) in acts.iter().enumerate().filter(|(_, a)| a.name.starts_with("knee")) {
            let q = q_of(&res.samples[w[1]], i);
            let stored = 0.5 * a.loads.spring_stiffness * q.min(0.0).powi(2);
            assert!(
                stored <= (e0 + work_in) * 1.01,
                "{}: {stored} J at {} s",
                a.joint,
                b.time
            );
            deepest = deepest.min(q);
        }
    }
    assert!(deepest < -0.1, "the knees hyperextend in flight ({deepest} rad)");
    // The springs turn the knees back before the apex.
    let rates: Vec<f64> = flight.iter().map(|&k| obs[k].joints[robot.actuator_q[0]][1]).collect();
    let turn = rates.iter().position(|&w| w > 1.0).expect("the knee turns back");
    assert!(rates[..turn].iter().any(|&w| w < -1.0), "{rates:?}");
    // Without the knee springs the knees swing further.
    let mut free = r.clone();
    for a in free
        .actuation
        .actuators
        .iter_mut()
        .filter(|a| a.name.starts_with("knee"))
    {
        a.loads.spring_stiffness = 0.0;
    }
    let job_free = prepare(&free, &default_scenario(&free)).unwrap();
    let res_free = run(&job_free);
    let deepest_free = res_free
        .samples
        .iter()
        .map(|s| q_of(s, 0))
        .fold(f64::INFINITY, f64::min);
    assert!(
        deepest_free < deepest - 0.05,
        "with springs {deepest} rad, without {deepest_free} rad"
    );
}

#[test]
fn the_delayed_valve_counter_movement_jump_slides_under_coulomb_friction() {
    // The pattern search's "highest found" jump with pinned feet (knee valves 267–400 ms, hip
    // valves 281–400 ms): the robot sags into a deep crouch first, then pushes.
    let r = robot();
    let mut sc = default_scenario(&r);
    for (joint, v) in &mut sc.valves {
        *v = if joint.starts_with("knee") {
            ValveSchedule::window(0.267, 0.4).unwrap()
        } else {
            ValveSchedule::window(0.281, 0.4).unwrap()
        };
    }
    sc.friction = Friction::Pinned;
    let pinned = run(&prepare(&r, &sc).unwrap());
    // Pinned, it needs more friction than the reference's μ = 0.9 while loaded ...
    assert!(pinned.friction_demand() > 0.9, "demand {}", pinned.friction_demand());
    sc.friction = Friction::Coulomb(0.9);
    let coulomb = run(&prepare(&r, &sc).unwrap());
    // ... so with Coulomb feet they slide while loaded, and the report says how far.
    let foot = coulomb
        .feet
        .iter()
        .max_by(|a, b| a.slip_distance.total_cmp(&b.slip_distance))
        .unwrap();
    assert!(foot.loaded_slip_time > 0.0 && foot.slip_distance > 1e-3, "{foot:?}");
    assert!(coulomb.slipped(0.9));
    assert!(
        coulomb.jump_height < pinned.jump_height,
        "{} vs {}",
        coulomb.jump_height,
        pinned.jump_height
    );
}

#[test]
fn pinned_feet_report_the_friction_they_need_while_loaded() {
    let r = robot();
    let mut sc = default_scenario(&r);
    sc.friction = Friction::Pinned;
    sc.output_interval = 1e-4;
    let job = prepare(&r, &sc).unwrap();
    let res = run(&job);
    let weight = r.model.total_mass() * r.model.gravity.norm();
    let floor = LOADED_FRACTION * weight;
    let foot = res.feet[0];
    // A finite demand (the ratio grows without bound only as F_n → 0, below the floor) ...
    assert!(foot.friction_demand.is_finite() && foot.friction_demand > 1.0 && foot.friction_demand < 100.0);
    // ... at least every sampled ratio while loaded ...
    let sampled = observations(&job, &res)
        .iter()
        .filter(|o| o.contact_force[0].z > floor)
        .map(|o| o.contact_force[0].x.hypot(o.contact_force[0].y) / o.contact_force[0].z)
        .fold(0.0, f64::max);
    assert!(
        foot.friction_demand >= sampled - 1e-9,
        "{} < {sampled}",
        foot.friction_demand
    );
    // ... and found where the normal force comes down to the 2 % floor.
    let mut until = sc.clone();
    until.end = EndCondition::TimeLimit;
    until.time_limit = foot.friction_demand_time;
    until.output_interval = until.time_limit;
    let j = prepare(&r, &until).unwrap();
    let last = observations(&j, &run(&j)).pop().unwrap();
    let f = last.contact_force[0];
    assert!(
        f.z > floor && f.z < floor * 1.01,
        "normal force {} at the demand, floor {floor}",
        f.z
    );
    assert!((f.x.hypot(f.y) / f.z - foot.friction_demand).abs() < 1e-3 * foot.friction_demand);
}

/// Short pushes that end with the legs near full extension and the feet almost unloaded: the
/// slide that starts there cannot go either way under Coulomb's law (friction would push the
/// foot along its motion and the normal force would run away), so the foot lifts off. Every
/// run ends, friction never does positive work, the ground forces stay bounded, and a foot
/// that lifts off without clearing the ground lands again instead of sinking through it.
#[test]
fn short_pushes_near_full_extension_neither_run_away_nor_sink_through_the_ground() {
    let r = robot();
    for close in [0.030, 0.031, 0.032, 0.033] {
        let mut sc = default_scenario(&r);
        for (_, v) in &mut sc.valves {
            *v = ValveSchedule::window(0.0, close).unwrap();
        }
        sc.end = EndCondition::TimeLimit;
        sc.time_limit = 1.0;
        let job = prepare(&r, &sc).unwrap();
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true)
            .unwrap_or_else(|e| panic!("valves 0–{close} s: {e}"));
        let weight = r.model.total_mass() * r.model.gravity.norm();
        let obs = observations(&job, &res);
        for o in &obs {
            let feet = o.contact_force.iter().zip(&o.contact_velocity).zip(&o.contact_position);
            for (((f, v), p), m) in feet.zip(&o.modes) {
                let power = f.x * v.x + f.y * v.y;
                assert!(
                    power <= 1e-12 || *m == FootMode::Stuck,
                    "0–{close} s, t {}: friction does {power} W on a {m:?} foot moving at {v} m/s",
                    o.time
                );
                assert!(f.z <= 5.0 * weight, "0–{close} s, t {}: normal force {} N", o.time, f.z);
                assert!(
                    p.z > -1e-5,
                    "0–{close} s, t {}: a foot {} m below the ground",
                    o.time,
                    p.z
                );
            }
        }
        let lifted = res
            .events
            .iter()
            .filter(|e| e.kind == ContactEventKind::Liftoff)
            .count();
        let landed = res
            .events
            .iter()
            .filter(|e| e.kind == ContactEventKind::Touchdown)
            .count();
        assert!(lifted > 0 && landed == lifted, "0–{close} s: {:?}", res.events);
        assert_eq!(res.end, EndReason::TimeLimit, "0–{close} s");
    }
}
