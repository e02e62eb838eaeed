//! Do stops at the straight pose let the built-in robot land? Squat jumps from the 60° crouch
//! (every valve opening at 0 s; the knees and the hips sealing at their own times, 30–150 ms in
//! 3 ms steps, 1681 schedules) simulated to rest (3 s) with Coulomb feet (μ = 0.9), for the
//! robot as built (`models/jumping_robot.toml`: its legs hyperextend and cross in the air) and
//! for `models/jumping_stops.toml` with several stop stiffnesses and dampings. Prints, per
//! variant, how the runs that flew ended, the runs the simulator could not finish, the lowest
//! and the highest jump (the torso's top at least `JUMP` above standing) that landed upright (at rest, the torso at least `UP` high) and the
//! earliest rest.
//! `cargo run --release --example landing_stops [first close ms] [last close ms] [step ms]`.

#[path = "common/close_times.rs"]
mod close_times;
use close_times::close_times;
use pamkit::model::Robot;
use pamkit::pneumatics::ValveSchedule;
use pamkit::sim::{EndCondition, EndReason, JumpResult, Scenario, SimWorkspace, prepare, simulate};
use rayon::prelude::*;

/// The least torso height of a robot that has landed upright, m (standing: 1.10 m).
const UP: f64 = 0.9;

/// The least top of a flight above standing height that counts as a jump, m.
const JUMP: f64 = 0.01;

/// Stop variants swept after the file's own: (stiffness N·m/rad, damping s/rad).
const VARIANTS: [(f64, f64); 4] = [(100.0, 0.3), (300.0, 3.0), (1000.0, 1.0), (3000.0, 1.0)];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let closes = close_times(30.0, 150.0, 3.0)?;
    let (first, last) = (closes[0], closes[closes.len() - 1]);
    let grid: Vec<(f64, f64)> = closes
        .iter()
        .flat_map(|&k| closes.iter().map(move |&h| (k, h)))
        .collect();
    let stops = Robot::jumping_stops()?;
    let file_stop = stops.actuation.actuators[0]
        .loads
        .stop
        .ok_or("models/jumping_stops.toml has no stop")?;
    let mut variants = vec![
        ("as built".to_string(), Robot::jumping_robot()?),
        (
            format!(
                "stops {} N·m/rad, {} s/rad (the file's)",
                file_stop.stiffness, file_stop.damping
            ),
            stops.clone(),
        ),
    ];
    for (k, alpha) in VARIANTS {
        let mut r = stops.clone();
        for a in &mut r.actuation.actuators {
            if let Some(st) = a.loads.stop.as_mut() {
                st.stiffness = k;
                st.damping = alpha;
            }
        }
        variants.push((format!("stops {k} N·m/rad, {alpha} s/rad"), r));
    }
    println!(
        "{} squat jumps per robot (knees and hips sealing at {:.0}–{:.0} ms); Coulomb feet μ = 0.9, to rest (3 s); upright: torso ≥ {UP} m",
        grid.len(),
        first * 1e3,
        last * 1e3
    );
    println!(
        "| robot | flew | landed upright | fell | still moving | not finished | lowest jump landed upright | highest | earliest rest |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let started = std::time::Instant::now();
    for (name, robot) in &variants {
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut scenario = Scenario::default_jump(&joints);
        scenario.end = EndCondition::Rest;
        scenario.time_limit = 3.0;
        let base = prepare(robot, &scenario)?;
        let runs: Vec<Result<JumpResult, String>> = grid
            .par_iter()
            .map_init(
                || SimWorkspace::new(&base.robot),
                |sw, &(knee, hip)| {
                    let mut job = base.clone();
                    for a in &mut job.robot.actuation.actuators {
                        let close = if a.joint.starts_with("knee") { knee } else { hip };
                        a.valve = ValveSchedule::window(0.0, close).map_err(|e| e.to_string())?;
                    }
                    simulate(&job, sw, false).map_err(|e| e.to_string())
                },
            )
            .collect();
        let flew: Vec<&JumpResult> = runs.iter().flatten().filter(|r| !r.flights.is_empty()).collect();
        let upright = |r: &JumpResult| r.end == EndReason::Rest && r.end_root_height >= UP;
        let count = |f: &dyn Fn(&JumpResult) -> bool| flew.iter().filter(|r| f(r)).count();
        let landed: Vec<&JumpResult> = flew.iter().copied().filter(|r| upright(r)).collect();
        let highest = landed
            .iter()
            .max_by(|a, b| a.flights[0].apex_height.total_cmp(&b.flights[0].apex_height))
            .map_or("none".into(), |r| {
                format!("{:.3} m, at rest at {:.2} s", r.flights[0].apex_height, r.end_time)
            });
        let lowest = landed
            .iter()
            .filter(|r| r.flights[0].apex_height > JUMP)
            .min_by(|a, b| a.flights[0].apex_height.total_cmp(&b.flights[0].apex_height))
            .map_or("none".into(), |r| {
                format!("{:.3} m, at rest at {:.2} s", r.flights[0].apex_height, r.end_time)
            });
        let earliest = landed
            .iter()
            .min_by(|a, b| a.end_time.total_cmp(&b.end_time))
            .map_or("none".into(), |r| {
                format!("{:.2} s after a {:.3} m jump", r.end_time, r.flights[0].apex_height)
            });
        println!(
            "| {name} | {} | {} | {} | {} | {} | {lowest} | {highest} | {earliest} |",
            flew.len(),
            landed.len(),
            count(&|r| r.end == EndReason::Fell),
            count(&|r| r.end == EndReason::TimeLimit),
            runs.iter().filter(|r| r.is_err()).count(),
        );
    }
    println!("({:.1} s)", started.elapsed().as_secs_f64());
    Ok(())
}
