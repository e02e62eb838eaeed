//! Can a squat jump of the built-in robot land upright and come to rest? Random valve
//! schedules with two inflations per joint group — the jump's window (inflate at 0 s, seal at
//! the squat jump's close time), then vent, inflate and seal again to catch the robot —
//! simulated to rest with Coulomb feet (μ = 0.9, 1.5 s). Prints how the runs ended and the
//! schedules that landed, best (earliest at rest) first.
//! `cargo run --release --example landing_search [schedules] [seed] [jump close time ms]`.

use pamkit::model::Robot;
use pamkit::pneumatics::{ValveAction, ValveEvent, ValveSchedule};
use pamkit::sim::{EndCondition, LandingOutcome, Scenario, SimWorkspace, prepare, simulate};
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

/// One joint group's catch: vent, re-inflate and seal times, s.
#[derive(Debug, Clone, Copy)]
struct Catch {
    vent: f64,
    inflate: f64,
    seal: f64,
}

fn schedule(close: f64, c: Catch) -> Result<ValveSchedule, Box<dyn std::error::Error>> {
    let ev = |time, action| ValveEvent { time, action };
    Ok(ValveSchedule::new(vec![
        ev(0.0, ValveAction::Inflate),
        ev(close, ValveAction::Seal),
        ev(c.vent, ValveAction::Vent),
        ev(c.inflate, ValveAction::Inflate),
        ev(c.seal, ValveAction::Seal),
    ])?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args().nth(1).map_or(Ok(2000), |s| s.parse())?;
    let seed: u64 = std::env::args().nth(2).map_or(Ok(1), |s| s.parse())?;
    let close: f64 = std::env::args().nth(3).map_or(Ok(67.0), |s| s.parse::<f64>())? * 1e-3;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.end = EndCondition::Rest;
    scenario.time_limit = 1.5;
    let base = prepare(&robot, &scenario)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut draw = || {
        let vent = close + rng.random_range(0.0..0.6);
        let inflate = vent + rng.random_range(0.005..0.5);
        Catch {
            vent,
            inflate,
            seal: inflate + rng.random_range(0.005..0.15),
        }
    };
    let catches: Vec<(Catch, Catch)> = (0..n).map(|_| (draw(), draw())).collect();
    let started = std::time::Instant::now();
    let runs: Vec<_> = catches
        .par_iter()
        .map_init(
            || SimWorkspace::new(&base.robot),
            |sw, &(knee, hip)| {
                let mut job = base.clone();
                for a in &mut job.robot.actuation.actuators {
                    let c = if a.name.starts_with("knee") { knee } else { hip };
                    a.valve = schedule(close, c).ok()?;
                }
                simulate(&job, sw, false).ok().map(|r| (knee, hip, r))
            },
        )
        .collect();
    let count = |o: Option<LandingOutcome>| runs.iter().flatten().filter(|(_, _, r)| r.landing() == o).count();
    println!(
        "{n} schedules (seed {seed}, jump window 0–{:.0} ms), {:.1} s: {} landed at rest, {} fell after touching down, {} still moving at 1.5 s, {} never touched down, {} failed to simulate",
        close * 1e3,
        started.elapsed().as_secs_f64(),
        count(Some(LandingOutcome::Landed)),
        count(Some(LandingOutcome::Fallen)),
        count(Some(LandingOutcome::Moving)),
        count(None),
        runs.iter().filter(|r| r.is_none()).count()
    );
    // The landed ones first (earliest at rest), then those still moving (highest torso).
    let mut landed: Vec<_> = runs
        .iter()
        .flatten()
        .filter(|(_, _, r)| matches!(r.landing(), Some(LandingOutcome::Landed | LandingOutcome::Moving)))
        .collect();
    landed.sort_by(|a, b| {
        (b.2.end == pamkit::sim::EndReason::Rest)
            .cmp(&(a.2.end == pamkit::sim::EndReason::Rest))
            .then(a.2.end_time.total_cmp(&b.2.end_time))
            .then(b.2.end_root_height.total_cmp(&a.2.end_root_height))
    });
    for (knee, hip, r) in landed.iter().take(5) {
        let ms = |c: &Catch| {
            format!(
                "vent {:.0}, inflate {:.0}, seal {:.0} ms",
                c.vent * 1e3,
                c.inflate * 1e3,
                c.seal * 1e3
            )
        };
        println!(
            "  {} at {:.3} s, jump {:.3} m, torso {:.3} m tilted {:.1}°, slid {:.1} mm: knees {}; hips {}",
            r.landing().map_or("", LandingOutcome::name),
            r.end_time,
            r.jump_height,
            r.end_root_height,
            r.end_tilt.to_degrees(),
            r.largest_slide() * 1e3,
            ms(knee),
            ms(hip)
        );
    }
    Ok(())
}
