//! The planner on a robot with a fixed joint (issue 14, item 7): the built-in robot with a
//! 0.2 kg head bolted on top of the torso plans a jump whose hard-valve simulation reaches
//! the target, and the head adds its weight to the torso's (a lower jump for the same valves).

use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::description::parse_sdf;
use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{plan_jump, planner_lm};
use pamkit::robots::jumping::SDF;
use pamkit::sim::{Scenario, SimWorkspace, prepare, simulate};

const HEAD: &str = r#"
    <link name="head">
      <pose>0 0 1.2 0 0 0</pose>
      <inertial>
        <mass>0.2</mass>
        <inertia><ixx>2e-4</ixx><ixy>0</ixy><ixz>0</ixz><iyy>2e-4</iyy><iyz>0</iyz><izz>2e-4</izz></inertia>
      </inertial>
    </link>
    <joint name="neck" type="fixed">
      <parent>torso</parent>
      <child>head</child>
    </joint>
"#;

fn robot(with_head: bool) -> Robot {
    let sdf = if with_head {
        SDF.replace("  </model>", &format!("{HEAD}  </model>"))
    } else {
        SDF.to_string()
    };
    let model = parse_sdf(&sdf, "jumping_robot_with_head.sdf").unwrap();
    Robot::new(model, parse_actuation(JUMPING_ROBOT_ACTUATION, "built in").unwrap()).unwrap()
}

fn job(r: &Robot) -> pamkit::sim::PreparedJump {
    let joints: Vec<&str> = r.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(r, &Scenario::default_jump(&joints)).unwrap()
}

#[test]
fn a_robot_with_a_fixed_joint_plans_and_jumps_to_its_target() {
    let (plain, headed) = (robot(false), robot(true));
    assert_eq!(headed.model.joints.len(), plain.model.joints.len() + 1);
    let height = |r: &Robot| simulate(&job(r), &mut SimWorkspace::new(r), false).unwrap().jump_height;
    assert!(
        height(&headed) < height(&plain),
        "the head's weight lowers the same jump"
    );
    let target = 0.10;
    let settings = PlanSettings {
        target_height: target,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&job(&headed), &settings, planner_lm(40)).unwrap();
    assert!(plan.dynamics_satisfied);
    assert!(
        (plan.simulated_height - target).abs() < 0.005,
        "simulated {} m for a {target} m target",
        plan.simulated_height
    );
}
