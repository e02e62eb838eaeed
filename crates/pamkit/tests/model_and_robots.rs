//! The whole-robot model and the built-in robot: the state layout round-trips a configuration,
//! the derivative conserves air across tank, muscles and vented air and moves the joints at
//! their rates, and the built-in crouch is mirror-symmetric with both feet on the ground.

use pamkit::actuation::Switching;
use pamkit::model::{Robot, RobotWorkspace, StateLayout, robot_derivative};
use pamkit::multibody::{Workspace, forward_kinematics};
use pamkit::robots::jumping;
use pamkit::sim::{Scenario, prepare};

fn robot() -> Robot {
    Robot::jumping_robot().unwrap()
}

#[test]
fn the_state_layout_round_trips_a_configuration() {
    let r = robot();
    let mut ws = Workspace::new(&r.model);
    let mut config = jumping::crouch(&r.model, &mut ws, 0.7).unwrap();
    config.base.trans.x = 0.3;
    let layout = StateLayout::new(&r.model, r.actuation.actuators.len());
    let mut y = vec![0.0; layout.len()];
    layout.set_configuration(&mut y, &config);
    let mut back = r.model.neutral();
    layout.configuration(&y, &mut back);
    assert_eq!(back.q, config.q);
    assert!((back.base.trans - config.base.trans).norm() < 1e-15);
    assert!((back.base.rot - config.base.rot).norm() < 1e-12);
    assert_eq!(
        layout.len(),
        7 + layout.nq + layout.nv + layout.na + 2,
        "pose, joints, velocity, muscles, tank and vented air"
    );
}

#[test]
fn the_derivative_conserves_air_and_moves_the_configuration_by_its_velocity() {
    let r = robot();
    let joints: Vec<&str> = r.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&r, &Scenario::default_jump(&joints)).unwrap();
    let mut rw = RobotWorkspace::new(&job.robot);
    let l = rw.layout;
    let mut y = job.y0.clone();
    // Some joint rates, so the configuration derivative is not trivially zero.
    for (k, v) in y[l.v() + 6..l.v() + l.nv].iter_mut().enumerate() {
        *v = 0.3 * (k as f64 + 1.0);
    }
    let mut dy = vec![0.0; l.len()];
    let feet = [0, 1];
    // Valves of the default jump are open at 0.05 s: air flows from the tank into the muscles.
    robot_derivative(&job.robot, &mut rw, 0.05, Switching::Hard, &y, &feet, &[], &mut dy).unwrap();
    let into_muscles: f64 = (0..l.na).map(|i| dy[l.muscles() + i]).sum();
    let vented = dy[l.vented()];
    let to_vent: f64 = (0..l.na).map(|i| rw.actuators[i].flow_to_vent).sum();
    assert_eq!(vented, to_vent, "the vented mass grows by the vent flows");
    assert!(into_muscles > 0.0, "open valves fill the muscles");
    assert!(
        (dy[l.tank()] + into_muscles + vented).abs() <= 1e-15 * into_muscles.abs().max(1e-12),
        "tank {} against muscles {into_muscles} and vents {vented}",
        dy[l.tank()]
    );
    // Joint positions change at the joint rates.
    for k in 0..job.robot.model.nq {
        let iv = job.robot.model.v_of_q(k);
        assert_eq!(dy[l.q() + k], y[l.v() + iv], "q̇[{k}]");
    }
}

#[test]
fn the_built_in_crouch_is_mirror_symmetric_with_both_feet_on_the_ground() {
    let model = jumping::model().unwrap();
    let mut ws = Workspace::new(&model);
    for theta in [0.2, 0.6, 1.0] {
        let config = jumping::crouch(&model, &mut ws, theta).unwrap();
        forward_kinematics(&model, &mut ws, &config);
        let [right, left] = jumping::feet(&model).unwrap();
        let foot = |c: usize| {
            let k = &model.contacts[c];
            ws.pose[k.link].transform_point(&k.point)
        };
        let (fr, fl) = (foot(right), foot(left));
        assert!(
            fr.z.abs() < 1e-12 && fl.z.abs() < 1e-12,
            "θ = {theta}: feet at {fr} and {fl}"
        );
        // The legs are mirror images about the torso (feet at ∓0.275 m when standing).
        assert!(
            (fr.x + fl.x).abs() < 1e-12,
            "θ = {theta}: feet at x = {} and {}",
            fr.x,
            fl.x
        );
        assert!(
            fr.x < 0.0 && fl.x > 0.0,
            "θ = {theta}: the right foot on −x, the left on +x"
        );
        let torso = ws.pose[model.link_index("torso").unwrap()];
        assert!(
            (torso.rot.column(2).z - 1.0).abs() < 1e-12,
            "θ = {theta}: the torso is level"
        );
        // Thesis robot: 0.55 m links, so the torso sits 2·0.55·cos θ above the ground.
        assert!(
            (torso.trans.z - 1.1 * theta.cos()).abs() < 1e-12,
            "θ = {theta}: torso {}",
            torso.trans.z
        );
    }
}
