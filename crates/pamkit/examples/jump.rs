//! Simulate the default jump of the built-in robot at a few source pressures and print
//! the jump heights: the library calls behind `pamkit simulate`.

use pamkit::model::Robot;
use pamkit::sim::{Scenario, SimWorkspace, prepare, simulate};
use pamkit::units::parse_pressure_abs;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&joints);
    for source in ["45 psi", "55 psi", "65 psi", "550 kPa"] {
        scenario.source_pressure = Some(parse_pressure_abs(source)?);
        let job = prepare(&robot, &scenario)?;
        let mut sw = SimWorkspace::new(&job.robot);
        let r = simulate(&job, &mut sw, false)?;
        let liftoff = r.liftoff_time().unwrap_or(f64::NAN);
        println!(
            "{source:>8}: liftoff {:.1} ms, apex {:.1} ms, jump height {:.3} m ({} steps)",
            liftoff * 1e3,
            r.apex_time.unwrap_or(f64::NAN) * 1e3,
            r.jump_height,
            r.stats.steps
        );
    }
    Ok(())
}
