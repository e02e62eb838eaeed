//! The planner's acceptance grid: the thesis' targets (0.10, 0.15, 0.20 m) and eight from 0.1 m
//! up to 95 % of a reference height — by default the default scenario's jump with every valve
//! open from 0 s to the planning horizon — each planned with eight valve times, for the
//! built-in robot and for one with a 10 % smaller left knee pulley, and checked against a
//! tight-tolerance simulation. It also prints the highest jump a pattern search with the simulator finds over
//! the four symmetric valve times (with late openings the robot first sags into a deeper
//! crouch, a counter-movement the default start pose does not have). Prints a table per robot
//! (target, the graph's apex, the simulation, their difference, the miss, the apex twist, the
//! friction the pinned feet need, solves, time).
//! `cargo run --release --example plan_grid [intervals per phase] [reference height m]`.

use pamkit::description::scenario::IntegratorChoice;
use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{job_with_windows, plan_jump, planner_lm, simulate_windows};
use pamkit::sim::{Scenario, SimWorkspace, prepare, simulate};
use pamkit::transmission::{Pulley, Transmission};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: usize = std::env::args().nth(1).map_or(Ok(10), |s| s.parse())?;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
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
    let slid: f64 = coulomb.largest_slide();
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
    let n = 8;
    let mut targets = vec![0.10, 0.15, 0.20];
    targets.extend((0..n).map(|i| 0.1 + (0.95 * max - 0.1) * i as f64 / (n - 1) as f64));
    println!(
        "the thesis' targets and {n} from 0.1 m to 95 % of {max:.4} m; {steps} intervals per phase, eight valve times"
    );
    let small = {
        let mut robot = Robot::jumping_robot()?;
        if let Some(a) = robot.actuation.actuators.iter_mut().find(|a| a.name == "knee_l")
            && let Transmission::Pulley(p) = &a.transmission
        {
            a.transmission = Pulley::new(0.9 * p.radius())?.into();
        }
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        prepare(&robot, &Scenario::default_jump(&joints))?
    };
    for (name, job) in [("built-in robot", &job), ("left knee pulley 10 % smaller", &small)] {
        let mut tight = job.clone();
        tight.scenario.integrator = IntegratorChoice::Dopri5 {
            rtol: 1e-10,
            max_step: 2e-4,
        };
        println!("\n{name}");
        println!("target_m  planned_m  simulated_m  graph-sim_mm  sim-target_mm  twist  mu_needed  solves  time_s");
        let (mut ok, mut times) = (0, Vec::new());
        for &target in &targets {
            let s = PlanSettings {
                target_height: target,
                steps_per_phase: steps,
                ..settings.clone()
            };
            let plan = plan_jump(job, &s, planner_lm(40))?;
            let dt = plan.timing.total.as_secs_f64();
            times.push(dt);
            let simulated = simulate_windows(&tight, &plan.windows)?.jump_height;
            let last = plan.graph.knots.last().ok_or("no knots")?;
            let twist = plan.graph.values.vector(last.rigid.twist[0])?;
            let spin = twist.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (gs, st) = (plan.planned_height - simulated, simulated - target);
            ok += usize::from(plan.dynamics_satisfied && gs.abs() <= 3e-3 && st.abs() <= 0.01);
            println!(
                "{target:8.4}  {:9.4}  {simulated:11.4}  {:+12.2}  {:+13.2}  {spin:5.3}  {:9.2}  {:6}  {dt:6.3}",
                plan.planned_height,
                gs * 1e3,
                st * 1e3,
                plan.verification.friction_demand(),
                plan.solves
            );
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{ok}/{} converged, graph within 3 mm of the simulation and the simulation within 1 cm of the target; time median {:.3} s, max {:.3} s",
            targets.len(),
            times[times.len() / 2],
            times[times.len() - 1]
        );
    }
    Ok(())
}
