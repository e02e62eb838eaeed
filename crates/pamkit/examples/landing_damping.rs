//! Why the built-in robot does not land, and what would let it: squat jumps from the 60° crouch
//! (every valve inflating from 0 s and sealing at a swept close time) simulated to rest with
//! Coulomb feet (μ = 0.9, 3 s), for the thesis' joint damping (0.03 N·m·s/rad, §5.2) and larger
//! ones. In flight the sealed muscles swing the light legs out past straight (the antagonistic
//! springs, 2.1–2.5 N·m/rad, barely slow them); joint damping is what holds them under the
//! body. Prints, per damping, how the runs that flew end — a jump (the torso above its standing
//! height at the top) or a crouched hop (below it) — and the highest flight that lands upright
//! (at rest, the torso at least `UP` high).
//! `cargo run --release --example landing_damping [first close ms] [last close ms] [step ms]`.

#[path = "common/close_times.rs"]
mod close_times;
use close_times::close_times;
use pamkit::model::Robot;
use pamkit::pneumatics::ValveSchedule;
use pamkit::sim::{EndCondition, EndReason, JumpResult, Scenario, SimWorkspace, prepare, simulate};
use rayon::prelude::*;

/// The least torso height of a robot that has landed upright, m (standing: 1.10 m; the
/// default crouch: 0.55 m).
const UP: f64 = 0.7;
/// Joint dampings swept, N·m·s/rad: the thesis' estimate first.
const DAMPINGS: [f64; 7] = [0.03, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let closes = close_times(30.0, 120.0, 2.0)?;
    let (first, last) = (closes[0], closes[closes.len() - 1]);
    let robot = Robot::jumping_robot()?;
    let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.end = EndCondition::Rest;
    scenario.time_limit = 3.0;
    println!(
        "{} squat jumps per damping, sealing at {:.0}–{:.0} ms; Coulomb feet μ = 0.9, to rest (3 s); upright: torso ≥ {UP} m",
        closes.len(),
        first * 1e3,
        last * 1e3
    );
    println!(
        "| damping N·m·s/rad | jumps (above standing) | of them landed upright | crouched hops | of them landed upright | fell | still moving | highest upright landing |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let started = std::time::Instant::now();
    for b in DAMPINGS {
        let mut damped = robot.clone();
        for a in &mut damped.actuation.actuators {
            a.loads.damping = b;
        }
        let base = prepare(&damped, &scenario)?;
        let runs: Vec<(f64, JumpResult)> = closes
            .par_iter()
            .map_init(
                || SimWorkspace::new(&base.robot),
                |sw, &close| -> Result<(f64, JumpResult), String> {
                    let mut job = base.clone();
                    for a in &mut job.robot.actuation.actuators {
                        a.valve = ValveSchedule::window(0.0, close).map_err(|e| e.to_string())?;
                    }
                    simulate(&job, sw, false).map(|r| (close, r)).map_err(|e| e.to_string())
                },
            )
            .collect::<Result<_, _>>()?;
        let flew: Vec<&(f64, JumpResult)> = runs.iter().filter(|(_, r)| !r.flights.is_empty()).collect();
        let upright = |r: &JumpResult| r.end == EndReason::Rest && r.end_root_height >= UP;
        let jump = |r: &JumpResult| r.flights[0].apex_height > 0.0;
        let count = |f: &dyn Fn(&JumpResult) -> bool| flew.iter().filter(|(_, r)| f(r)).count();
        let best = flew
            .iter()
            .filter(|(_, r)| upright(r))
            .max_by(|a, b| a.1.flights[0].apex_height.total_cmp(&b.1.flights[0].apex_height));
        let best = best.map_or("none".to_string(), |(close, r)| {
            format!(
                "sealing at {:.0} ms: the torso's top {:.3} m from standing, at rest at {:.2} s {:.3} m high",
                close * 1e3,
                r.flights[0].apex_height,
                r.end_time,
                r.end_root_height
            )
        });
        println!(
            "| {b} | {} | {} | {} | {} | {} | {} | {best} |",
            count(&jump),
            count(&|r| jump(r) && upright(r)),
            count(&|r| !jump(r)),
            count(&|r| !jump(r) && upright(r)),
            count(&|r| r.end == EndReason::Fell),
            count(&|r| r.end == EndReason::TimeLimit)
        );
    }
    println!("({:.1} s)", started.elapsed().as_secs_f64());
    Ok(())
}
