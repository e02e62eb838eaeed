//! One evaluation of the built-in robot's actuation (`actuation::update`): air conservation,
//! torque directions and the sigmoid valve blend (an integration test: the actuation file's
//! reader sits above `actuation` in the layers).
use pamkit::actuation::*;
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::pneumatics::ValveSchedule;

fn robot() -> Actuation {
    let mut a = parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in").unwrap();
    for x in &mut a.actuators {
        x.valve = ValveSchedule::window(0.0, 0.15).unwrap();
    }
    a
}

#[test]
fn air_is_conserved_between_tank_and_muscles_while_inflating() {
    let a = robot();
    let n = a.actuators.len();
    let mut out = vec![ActuatorOutput::default(); n];
    let mut tank = a.initial_tank_mass();
    let mut m: Vec<f64> = (0..n).map(|i| a.initial_muscle_mass(i)).collect();
    let total0 = tank + m.iter().sum::<f64>();
    let q = [0.0; 4];
    let dt = 1e-5;
    let mut prev_p = vec![0.0; n];
    for k in 0..8000 {
        let t = k as f64 * dt;
        let rate = actuation_update(&a, t, Switching::Hard, tank, &m, &q, &q, &q, &mut out);
        let into: f64 = out.iter().map(|o| o.flow_from_tank).sum();
        assert!(
            (rate + into).abs() <= 1e-15,
            "tank rate must be minus the flow it feeds"
        );
        tank += rate * dt;
        for i in 0..n {
            m[i] += out[i].mass_rate * dt;
            assert!(
                out[i].balance.pressure >= prev_p[i] - 1e-6 || t > 0.15,
                "pressure falls while inflating"
            );
            prev_p[i] = out[i].balance.pressure;
        }
        let total = tank + m.iter().sum::<f64>();
        assert!(
            (total - total0).abs() < 1e-12 * total0,
            "air mass drifted by {}",
            total - total0
        );
    }
    // Sealed after 0.15 s: no flow.
    let _ = actuation_update(&a, 0.2, Switching::Hard, tank, &m, &q, &q, &q, &mut out);
    assert!(out.iter().all(|o| o.mass_rate == 0.0));
}

#[test]
fn muscles_drive_their_joints_toward_extension() {
    let a = robot();
    let mut out = vec![ActuatorOutput::default(); 4];
    let m: Vec<f64> = (0..4).map(|i| a.initial_muscle_mass(i) * 4.0).collect();
    actuation_update(
        &a,
        0.05,
        Switching::Hard,
        a.initial_tank_mass(),
        &m,
        &[0.0; 4],
        &[0.0; 4],
        &[0.0; 4],
        &mut out,
    );
    for (x, o) in a.actuators.iter().zip(&out) {
        assert!(o.balance.force > 100.0, "pressurized muscle pulls");
        // Knees extend toward negative angles, hips toward positive.
        let expect = if x.joint.starts_with("knee") { -1.0 } else { 1.0 };
        assert_eq!(o.joint_torque.signum(), expect, "{}", x.joint);
        assert!((o.joint_torque.abs() - 0.04 * o.balance.force).abs() < 1e-9);
    }
}

#[test]
fn sigmoid_switching_agrees_away_from_switches() {
    let a = robot();
    let m: Vec<f64> = (0..4).map(|i| a.initial_muscle_mass(i)).collect();
    for t in [0.05, 0.1, 0.3] {
        let mut hard = vec![ActuatorOutput::default(); 4];
        let mut soft = vec![ActuatorOutput::default(); 4];
        let rh = actuation_update(
            &a,
            t,
            Switching::Hard,
            a.initial_tank_mass(),
            &m,
            &[0.0; 4],
            &[0.0; 4],
            &[0.0; 4],
            &mut hard,
        );
        let rs = actuation_update(
            &a,
            t,
            Switching::Sigmoid,
            a.initial_tank_mass(),
            &m,
            &[0.0; 4],
            &[0.0; 4],
            &[0.0; 4],
            &mut soft,
        );
        assert!((rh - rs).abs() <= 1e-6 * rh.abs().max(1e-9), "t = {t}: {rh} vs {rs}");
    }
}
