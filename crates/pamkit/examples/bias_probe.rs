use pamkit::model::Robot;
use pamkit::plan::jump::{assemble::PlanSettings, solve::*};
use pamkit::sim::{Scenario, prepare};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints))?;
    let cases: Vec<Vec<(f64, f64)>> = vec![
        vec![(0.0, 0.12); 4],
        vec![(0.0, 0.2); 4],
        vec![(0.0, 0.3); 4],
        vec![(0.0132, 0.31), (0.022, 0.301), (0.022, 0.301), (0.0132, 0.31)],
    ];
    for w in cases {
        let sim = simulate_windows(&job, &w)?;
        print!(
            "{:?}: sim {:.4} liftoff {:?}",
            w[0..2].to_vec(),
            sim.jump_height,
            sim.events.first().map(|e| e.time)
        );
        for steps in [12, 24, 36] {
            let s = PlanSettings {
                steps_per_phase: steps,
                ..PlanSettings::default()
            };
            let c = solve_consistent(&job, &s, Some(&w), planner_lm(80))?;
            print!(
                " | {steps}: {:.4} ({:.0e})",
                apex_height(&c.graph, c.standing)?,
                c.report.final_error
            );
        }
        println!();
    }
    Ok(())
}
