//! The planner's acceptance grid: eight targets from 0.1 m up to 90 % of the default scenario's
//! jump with its valves held open from 0 s to the horizon, each planned from the default initialization and verified by a
//! hard-valve simulation. Prints a table (target, planned, simulated, miss, solves,
//! iterations, time). `cargo run --release --example plan_grid [steps per phase]`.

use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{plan_jump, planner_lm, simulate_windows};
use pamkit::sim::{Scenario, prepare};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: usize = std::env::args().nth(1).map_or(Ok(12), |s| s.parse())?;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints))?;
    // The highest jump: what the planner reaches when asked for far more than the robot can do.
    let settings = PlanSettings::default();
    let t = std::time::Instant::now();
    let best = plan_jump(
        &job,
        &PlanSettings {
            target_height: 1.0,
            steps_per_phase: steps,
            ..settings.clone()
        },
        planner_lm(40),
    )?;
    let open = simulate_windows(&job, &vec![(0.0, settings.horizon); joints.len()])?.jump_height;
    // The grid's reference: the scenario's valves held open from 0 s to the horizon.
    let max = open;
    println!(
        "valves open to the horizon: {open:.4} m; best plan for 1 m: {max:.4} m with {:.1?} ms ({:.1} s)",
        best.windows.iter().map(|w| (w.0 * 1e3, w.1 * 1e3)).collect::<Vec<_>>(),
        t.elapsed().as_secs_f64()
    );
    println!("grid reference (valves open 0 s to the horizon): {max:.4} m; {steps} steps per phase");
    println!("target_m  planned_m  simulated_m  miss_cm  solves  iterations  time_s");
    let n = 8;
    let mut within = 0;
    let mut times = Vec::new();
    for i in 0..n {
        let target = 0.1 + (0.9 * max - 0.1) * i as f64 / (n - 1) as f64;
        let s = PlanSettings {
            target_height: target,
            steps_per_phase: steps,
            ..settings.clone()
        };
        let t = std::time::Instant::now();
        let plan = plan_jump(&job, &s, planner_lm(40))?;
        let dt = t.elapsed().as_secs_f64();
        times.push(dt);
        let miss = plan.simulated_height - target;
        within += usize::from(miss.abs() <= 0.02);
        println!(
            "{target:8.4}  {:9.4}  {:11.4}  {:+7.2}  {:6}  {:10}  {dt:6.2}",
            plan.planned_height,
            plan.simulated_height,
            miss * 100.0,
            plan.solves,
            plan.report.iterations
        );
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{within}/{n} within 2 cm; median time {:.2} s",
        (times[n / 2 - 1] + times[n / 2]) / 2.0
    );
    Ok(())
}
