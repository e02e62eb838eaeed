//! The acceptance test of the joint-torque sub-graph (thesis Fig. 5.4): a trajectory of the
//! simulator's actuation model, stepped as the planner collocates it (each muscle's air mass by
//! the valve window integrated over the step, the tank by what the muscles gain) while the
//! joints follow a prescribed motion, written into a graph of every factor the planner chains
//! per knot and per step has near-zero residuals.

use super::*;
use crate::actuation::{ActuatorOutput, Switching, actuation_update};
use crate::plan::factors::test_util::{robot, transmissions};
use crate::plan::graph::{Graph, Noise, ScalarKey, Values};
use crate::pneumatics::{ValveSchedule, tube_mass_flow};
use std::collections::BTreeMap;

/// Prescribed joint motion of actuator i: angle and rate at time t.
fn joint(i: usize, attach: f64, sign: f64, t: f64) -> (f64, f64) {
    let w = 3.0 + i as f64;
    let theta = -0.2 * (1.0 - (w * t).cos()) - 1.5 * t;
    let theta_dot = -0.2 * w * (w * t).sin() - 1.5;
    (attach + theta / sign, theta_dot / sign)
}

#[test]
fn simulated_trajectory_satisfies_the_whole_sub_graph() {
    let mut act = robot();
    let tr = transmissions();
    // Pulley knees (as built), a cam and a lever on the hips.
    act.actuators[1].transmission = tr[1].clone();
    act.actuators[2].transmission = tr[5].clone();
    let (t_open, t_close) = (0.004, 0.06);
    for a in &mut act.actuators {
        a.valve = ValveSchedule::window(t_open, t_close).unwrap();
    }
    let n = act.actuators.len();
    let (duration, steps) = (0.1, 50);
    let h = duration / steps as f64;
    let gas = act.gas;
    let c_valve = act.valve_time_constant;

    // Simulate the knots as `ValveStepMass` and `AirConservation` step them:
    // m_{k+1} = m_k + W_k·½(ṁ_open,k + ṁ_open,k+1), the tank losing the muscles' gain, solved
    // by fixed-point iteration on the muscle pressures at each step.
    let motion = |t: f64| -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|i| joint(i, act.actuators[i].attach_angle, act.actuators[i].stretch_sign, t))
            .unzip()
    };
    // The open-valve flow of every muscle at the tank mass and the muscles' balance pressures.
    let open_flows = |tank: f64, out: &[ActuatorOutput]| -> Vec<f64> {
        let p_tank = act.tank.pressure(&gas, tank);
        act.actuators
            .iter()
            .zip(out)
            .map(|(a, o)| tube_mass_flow(&a.tube, &gas, p_tank, o.balance.pressure, 0.0).mass_flow)
            .collect()
    };
    let mut out = vec![ActuatorOutput::default(); n];
    let mut knots = Vec::new(); // (t, tank mass, muscle masses, q, qd, outputs, open flows)
    let (mut tank, mut m) = (
        act.initial_tank_mass(),
        (0..n).map(|i| act.initial_muscle_mass(i)).collect::<Vec<_>>(),
    );
    let (q, qd) = motion(0.0);
    actuation_update(&act, 0.0, Switching::Hard, tank, &m, &q, &qd, &q, &mut out);
    let open = open_flows(tank, &out);
    knots.push((0.0, tank, m.clone(), q, qd, out.clone(), open));
    for k in 1..=steps {
        let (t0, t) = ((k - 1) as f64 * h, k as f64 * h);
        let w = window_integral(t0, t, t_open, t_close, c_valve);
        let (q, qd) = motion(t);
        let open0 = knots.last().unwrap().6.clone();
        let (tank0, m0) = (tank, m.clone());
        let mut open = open0.clone();
        for _ in 0..80 {
            for i in 0..n {
                m[i] = m0[i] + w * 0.5 * (open0[i] + open[i]);
            }
            tank = tank0 - (0..n).map(|i| m[i] - m0[i]).sum::<f64>();
            actuation_update(&act, t, Switching::Hard, tank, &m, &q, &qd, &q, &mut out);
            open = open_flows(tank, &out);
        }
        knots.push((t, tank, m.clone(), q, qd, out.clone(), open));
    }

    // The graph: shared valve times and phase duration; per knot the tank and every muscle.
    let mut v = Values::new();
    let mut g = Graph::new();
    let (to, tc, dur) = (v.add_scalar(t_open), v.add_scalar(t_close), v.add_scalar(duration));
    let cn = || Noise::constraint(1);
    struct Knot {
        t: ScalarKey,
        tank: ScalarKey,
        mass: Vec<ScalarKey>,
        open_flow: Vec<ScalarKey>,
    }
    let mut prev: Option<Knot> = None;
    for (t, tank_mass, masses, q, qd, outs, opens) in &knots {
        let p_tank = act.tank.pressure(&gas, *tank_mass);
        let tk = v.add_scalar(*t);
        let (ps, ms) = (v.add_scalar(p_tank), v.add_scalar(*tank_mass));
        g.add(TankGas::new(ps, ms, &act.tank, &gas, cn()).unwrap());
        let mut knot = Knot {
            t: tk,
            tank: ms,
            mass: Vec::new(),
            open_flow: Vec::new(),
        };
        for (i, (a, o)) in act.actuators.iter().zip(outs).enumerate() {
            let b = &o.balance;
            let [p, mass, vol, c, f, qk, qdk, tau, flow_open] = [
                b.pressure,
                masses[i],
                b.volume,
                b.contraction,
                b.force,
                q[i],
                qd[i],
                o.joint_torque,
                opens[i],
            ]
            .map(|x| v.add_scalar(x));
            let v_ref = a.muscle.volume(0.0).0;
            g.add(IdealGas::new(p, mass, vol, &gas, v_ref, cn()).unwrap());
            g.add(MuscleVolumeFactor::new(vol, c, &a.muscle, cn()).unwrap());
            g.add(MuscleForceFactor::new(f, p, c, &a.muscle, &gas, cn()).unwrap());
            g.add(TendonFactor::new(f, c, qk, a, cn()).unwrap());
            g.add(JointTorque::new(tau, f, qk, qdk, a, cn()).unwrap());
            g.add(TubeFlow::new(flow_open, ps, p, &a.tube, &gas, cn()).unwrap());
            knot.mass.push(mass);
            knot.open_flow.push(flow_open);
        }
        if let Some(pk) = &prev {
            g.add(KnotTime::new([pk.t, knot.t], dur, steps, cn()).unwrap());
            for i in 0..n {
                let f = ValveStepMass::new(
                    [pk.mass[i], knot.mass[i]],
                    [pk.open_flow[i], knot.open_flow[i]],
                    [pk.t, knot.t],
                    to,
                    tc,
                    c_valve,
                    cn(),
                );
                g.add(f.unwrap().with_scale(1e-6).unwrap());
            }
            let masses: Vec<[ScalarKey; 2]> = (0..n).map(|i| [pk.mass[i], knot.mass[i]]).collect();
            g.add(
                AirConservation::new([pk.tank, knot.tank], &masses, cn())
                    .unwrap()
                    .with_scale(1e-6)
                    .unwrap(),
            );
        }
        prev = Some(knot);
    }
    g.validate(&v).unwrap();
    // Largest residual of each kind, in its own unit (kPa, g/s, cm³, N, N·m, mg, s).
    let mut worst: BTreeMap<&str, f64> = BTreeMap::new();
    for f in g.factors() {
        let mut r = [0.0];
        f.evaluate(&v, &mut r).unwrap();
        let e = worst.entry(f.kind()).or_insert(0.0);
        *e = e.max(r[0].abs());
    }
    assert_eq!(worst.len(), 10, "{worst:?}");
    for (kind, r) in &worst {
        assert!(*r < 1e-6, "{kind}: residual {r:e} ({worst:?})");
    }
    // Whitened by σ = 1e-6 the total error stays of order one.
    assert!(g.error(&v).unwrap() < 1.0, "{worst:?}");
    // The muscles inflated and pulled.
    let last = &knots.last().unwrap().5;
    assert!(last.iter().all(|o| o.balance.pressure > 2e5 && o.balance.force > 50.0));
}

/// Given the air masses, joint state and tank pressure, the knot's factors determine the
/// muscle state: Levenberg–Marquardt from a perturbed guess recovers the simulator's tendon
/// balance, open-valve flow and torque.
#[test]
fn solving_one_knot_recovers_the_simulator_state() {
    use crate::plan::graph::factors::PriorScalar;
    use crate::plan::graph::{LmParams, optimize};
    let mut act = robot();
    act.actuators[1].transmission = transmissions()[1].clone();
    for a in &mut act.actuators {
        a.valve = ValveSchedule::window(0.0, 0.1).unwrap();
    }
    let gas = act.gas;
    let tank_mass = act.initial_tank_mass();
    let m: Vec<f64> = (0..4).map(|i| act.initial_muscle_mass(i) * (2.0 + i as f64)).collect();
    let (q, qd): (Vec<f64>, Vec<f64>) = (0..4)
        .map(|i| joint(i, act.actuators[i].attach_angle, act.actuators[i].stretch_sign, 0.05))
        .unzip();
    let mut out = vec![ActuatorOutput::default(); 4];
    let t = 0.05;
    actuation_update(&act, t, Switching::Sigmoid, tank_mass, &m, &q, &qd, &q, &mut out);
    let p_tank = act.tank.pressure(&gas, tank_mass);
    for (i, (a, o)) in act.actuators.iter().zip(&out).enumerate() {
        let b = &o.balance;
        assert!(b.taut);
        let open = tube_mass_flow(&a.tube, &gas, p_tank, b.pressure, 0.0).mass_flow;
        let mut v = Values::new();
        let mut g = Graph::new();
        let cn = || Noise::constraint(1);
        // Known: fixed by priors.
        let known = [p_tank, m[i], q[i], qd[i]].map(|x| v.add_scalar(x));
        for (k, x) in known.iter().zip([p_tank, m[i], q[i], qd[i]]) {
            g.add(PriorScalar::new(*k, x, cn()).unwrap());
        }
        let [ps, mass, qk, qdk] = known;
        // Unknown, started 10–30 % off.
        let truth = [b.pressure, b.volume, b.contraction, b.force, o.joint_torque, open];
        let guess = [1.2, 0.9, 0.7, 1.3, 0.8, 1.25];
        let [p, vol, c, f, tau, fo] = std::array::from_fn(|j| v.add_scalar(truth[j] * guess[j]));
        g.add(IdealGas::new(p, mass, vol, &gas, a.muscle.volume(0.0).0, cn()).unwrap());
        g.add(MuscleVolumeFactor::new(vol, c, &a.muscle, cn()).unwrap());
        g.add(MuscleForceFactor::new(f, p, c, &a.muscle, &gas, cn()).unwrap());
        g.add(TendonFactor::new(f, c, qk, a, cn()).unwrap());
        g.add(JointTorque::new(tau, f, qk, qdk, a, cn()).unwrap());
        g.add(TubeFlow::new(fo, ps, p, &a.tube, &gas, cn()).unwrap());
        let report = optimize(&g, &mut v, LmParams::default()).unwrap();
        assert!(report.converged(), "actuator {i}: {report}");
        for (j, (key, x)) in [p, vol, c, f, tau, fo].iter().zip(truth).enumerate() {
            let got = v.scalar(*key).unwrap();
            assert!(
                (got - x).abs() <= 1e-6 * x.abs().max(1e-3),
                "actuator {i}, unknown {j}: {got} vs {x}"
            );
        }
    }
}
