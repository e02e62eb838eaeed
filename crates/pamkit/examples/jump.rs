//! Simulate the default jump of the built-in robot and print its summary.

use pamkit::model::Robot;
use pamkit::sim::{Scenario, SimWorkspace, prepare, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
    let mut scenario = Scenario::default_jump(&joints);
    if let (Ok(rtol), Ok(max_step)) = (std::env::var("RTOL"), std::env::var("MAX_STEP")) {
        scenario.integrator = pamkit::sim::IntegratorChoice::Dopri5 {
            rtol: rtol.parse()?,
            max_step: max_step.parse()?,
        };
    }
    if let Ok(step) = std::env::var("RK4") {
        scenario.integrator = pamkit::sim::IntegratorChoice::Rk4 { step: step.parse()? };
    }
    let job = prepare(&robot, &scenario)?;
    let mut sw = SimWorkspace::new(&job.robot);
    let t0 = std::time::Instant::now();
    let r = simulate(&job, &mut sw, false)?;
    let dt = t0.elapsed();
    println!(
        "end {} at {:.6} s; jump height {:.6} m; COM rise {:.6} m",
        r.end.name(),
        r.end_time,
        r.jump_height,
        r.com_rise
    );
    for e in &r.events {
        println!(
            "  {} {} at {:.4} s",
            e.contact,
            if e.touchdown { "touchdown" } else { "liftoff" },
            e.time
        );
    }
    println!("stats {:?}; {:?} wall", r.stats, dt);
    println!("air {:?}, slips {:?}", r.air_mass, r.slips);
    println!("peaks {:?}", r.peaks);
    Ok(())
}
