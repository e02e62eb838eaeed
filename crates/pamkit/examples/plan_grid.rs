//! The planner's acceptance grid: eight targets from 0.1 m up to 90 % of a reference height —
//! by default the default scenario's jump with every valve open from 0 s to the planning
//! horizon — each planned from the default initialization and verified by a hard-valve
//! simulation. It also prints the highest jump a pattern search with the simulator finds over
//! the four symmetric valve times (with late openings the robot first sags into a deeper
//! crouch, a counter-movement the default start pose does not have). Prints a table (target, planned, simulated, miss, solves,
//! iterations, time).
//! `cargo run --release --example plan_grid [steps per phase] [reference height m]`.

use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{job_with_windows, plan_jump, planner_lm, simulate_windows};
use pamkit::sim::{Scenario, SimWorkspace, prepare, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: usize = std::env::args().nth(1).map_or(Ok(12), |s| s.parse())?;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints))?;
    // The highest jump of the default scenario: a pattern search with the simulator over the
    // four symmetric valve times (hip and knee openings and closes), from every valve open
    // 0 s to the horizon, steps of 32 ms halved down to 0.25 ms.
    let settings = PlanSettings::default();
    let t = std::time::Instant::now();
    let group = |i: usize| usize::from(joints[i].starts_with("knee"));
    let windows_of = |x: &[f64; 4]| -> Vec<(f64, f64)> {
        (0..joints.len())
            .map(|i| (x[2 * group(i)], x[2 * group(i) + 1]))
            .collect()
    };
    let height = |x: &[f64; 4]| -> f64 {
        let ok = (0..2).all(|g| x[2 * g] >= 0.0 && x[2 * g] + 2e-3 <= x[2 * g + 1] && x[2 * g + 1] <= settings.horizon);
        if !ok {
            return f64::NEG_INFINITY;
        }
        simulate_windows(&job, &windows_of(x)).map_or(f64::NEG_INFINITY, |r| r.jump_height)
    };
    let mut x = [0.0, settings.horizon, 0.0, settings.horizon];
    let open = height(&x);
    let mut best = open;
    let mut step = 0.032;
    let mut sims = 1;
    while step >= 2.5e-4 {
        let mut improved = false;
        for k in 0..4 {
            for d in [step, -step] {
                let mut y = x;
                y[k] += d;
                let h = height(&y);
                sims += 1;
                if h > best + 1e-7 {
                    (x, best, improved) = (y, h, true);
                }
            }
        }
        if !improved {
            step /= 2.0;
        }
    }
    println!(
        "valves open 0 s to the horizon: {open:.4} m; highest found: {best:.4} m with {:.1?} ms ({sims} simulations, {:.1} s)",
        windows_of(&x)
            .iter()
            .map(|w| (w.0 * 1e3, w.1 * 1e3))
            .collect::<Vec<_>>(),
        t.elapsed().as_secs_f64()
    );
    // The same valve times with the scenario's Coulomb feet (the pattern search pins them, as
    // the planner's graph does): does the highest jump survive real friction?
    let pinned = simulate_windows(&job, &windows_of(&x))?;
    let coulomb_job = job_with_windows(&job, &windows_of(&x))?;
    let coulomb = simulate(&coulomb_job, &mut SimWorkspace::new(&coulomb_job.robot), false)?;
    let slid: f64 = coulomb.feet.iter().map(|f| f.slip_distance).fold(0.0, f64::max);
    let loaded: f64 = coulomb.feet.iter().map(|f| f.loaded_slip_time).fold(0.0, f64::max);
    println!(
        "  pinned feet need μ ≥ {:.2}; with {}: {} ({}), feet slid {:.1} mm ({:.1} ms while loaded)",
        pinned.friction_demand(),
        job.scenario.friction.describe(),
        match (coulomb.end, coulomb.liftoff_time()) {
            (pamkit::sim::EndReason::Fell, _) => "no jump".into(),
            (_, Some(_)) => format!("{:.4} m", coulomb.jump_height),
            (_, None) => "no liftoff".into(),
        },
        coulomb.end.name(),
        slid * 1e3,
        loaded * 1e3
    );
    let max = match std::env::args().nth(2) {
        Some(r) => r.parse()?,
        None => open,
    };
    println!("grid: 0.1 m to 90 % of {max:.4} m; {steps} steps per phase");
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
