//! A directed search for a landing of the built-in robot: the particle swarm of thesis §6.2
//! (`pamkit::design::pso`) over a squat jump's close time and, per joint group (knees, hips),
//! a catch — vent, re-inflate, seal — simulated to rest (2 s), once with Coulomb feet (μ = 0.9)
//! and once with pinned feet. `landing_search` samples such schedules at random and finds no
//! landing; the swarm follows a score that rewards getting further:
//!
//! - no flight, or a jump under 0.1 m: 1000 and more;
//! - fell after touching down: 100 + 10 × (time left when it fell, s) — later falls score less;
//! - still moving at 2 s: 10 + 10 × (0.7 m − torso height)⁺;
//! - at rest with the torso under 0.7 m (collapsed): 5 + 10 × (0.7 m − torso height);
//! - at rest and up: 0.01 × torso tilt (degrees) — below 1, a landing.
//!
//! The same schedules make a double jump (issue 19: two flights of 0.15 m then 0.10 m, each
//! within 2 cm): with `double` the swarm minimizes the larger miss of the two flights' jump
//! heights, m (10 and more for a run with fewer than two flights), and reports how the run
//! ends after the second.
//!
//! `cargo run --release --example landing_swarm [landing|double] [particles] [iterations] [seed]`.

use pamkit::design::pso::{Bound, PsoSettings, pso_run};
use pamkit::model::Robot;
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{
    EndCondition, EndReason, Friction, JumpResult, LandingOutcome, PreparedJump, Scenario, SimWorkspace, prepare,
    simulate,
};

/// Simulated time, s.
const TIME_LIMIT: f64 = 2.0;
/// The least torso height of a robot that counts as up, m (standing: 1.10 m; the default
/// crouch: 0.95 m).
const UP: f64 = 0.7;

/// The design: the jump's seal time, then per group (knees, hips) the vent's delay after it,
/// the re-inflation's delay after the vent and the seal's after that, s.
fn bounds() -> Vec<Bound> {
    let catch = [
        Bound::linear(0.0, 0.8),
        Bound::linear(0.002, 0.5),
        Bound::linear(0.002, 0.3),
    ];
    let mut b = vec![Bound::linear(0.04, 0.15)];
    b.extend(catch);
    b.extend(catch);
    b
}

/// `base` with the schedules of design `x`, simulated (None if it fails).
fn run(base: &PreparedJump, sw: &mut SimWorkspace, x: &[f64]) -> Option<JumpResult> {
    let mut job = base.clone();
    for a in &mut job.robot.actuation.actuators {
        let k = if a.name.starts_with("knee") { 1 } else { 4 };
        let vent = x[0] + x[k];
        a.valve = ValveSchedule::from_pairs(&[
            (0.0, ValveAction::Inflate),
            (x[0], ValveAction::Seal),
            (vent, ValveAction::Vent),
            (vent + x[k + 1], ValveAction::Inflate),
            (vent + x[k + 1] + x[k + 2], ValveAction::Seal),
        ])
        .ok()?;
    }
    simulate(&job, sw, false).ok()
}

/// The score of the module docs (lower is further).
fn score(r: &JumpResult) -> f64 {
    if r.landing().is_none() || r.jump_height < 0.1 {
        return 1000.0 + 100.0 * (0.1 - r.jump_height).max(0.0);
    }
    match r.end {
        EndReason::Fell => 100.0 + 10.0 * (TIME_LIMIT - r.end_time),
        EndReason::Rest if r.end_root_height < UP => 5.0 + 10.0 * (UP - r.end_root_height),
        EndReason::Rest => 0.01 * r.end_tilt.abs().to_degrees(),
        _ => 10.0 + 10.0 * (UP - r.end_root_height).max(0.0),
    }
}

/// The double jump's targets: the two flights' jump heights, m.
const DOUBLE: [f64; 2] = [0.15, 0.10];

/// The double jump's score: the larger miss of the two flights' heights, m; 10 + the first's
/// miss with one flight, 20 with none.
fn double_score(r: &JumpResult) -> f64 {
    let miss = |k: usize| (r.flights[k].apex_height - DOUBLE[k]).abs();
    match r.flights.len() {
        0 => 20.0,
        1 => 10.0 + miss(0),
        _ => miss(0).max(miss(1)),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let double = match std::env::args().nth(1).as_deref() {
        None | Some("landing") => false,
        Some("double") => true,
        Some(other) => return Err(format!("{other:?}: expected landing or double").into()),
    };
    let arg = |i: usize, default: u64| std::env::args().nth(i).map_or(Ok(default), |s| s.parse::<u64>());
    let settings = PsoSettings {
        particles: usize::try_from(arg(2, 128)?)?,
        iterations: usize::try_from(arg(3, 80)?)?,
        seed: arg(4, 3)?,
        ..PsoSettings::default()
    };
    let objective = if double { double_score } else { score };
    let robot = Robot::jumping_robot()?;
    let names: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    for (feet, friction) in [
        ("Coulomb μ = 0.9", Friction::Coulomb(0.9)),
        ("pinned", Friction::Pinned),
    ] {
        let mut scenario = Scenario::default_jump(&names);
        scenario.end = EndCondition::Rest;
        scenario.time_limit = TIME_LIMIT;
        scenario.friction = friction;
        let base = prepare(&robot, &scenario)?;
        let started = std::time::Instant::now();
        let b = bounds();
        let state = pso_run(
            &settings,
            &b,
            None,
            &|| SimWorkspace::new(&base.robot),
            &|sw: &mut SimWorkspace, x: &[f64]| run(&base, sw, x).map_or(f64::INFINITY, |r| objective(&r)),
            |_| true,
        )?;
        let x = state.best_design(&b);
        let r = run(&base, &mut SimWorkspace::new(&base.robot), &x).ok_or("the best design does not simulate")?;
        let ms = |k: usize| {
            let vent = x[0] + x[k];
            format!(
                "vent {:.0}, inflate {:.0}, seal {:.0} ms",
                vent * 1e3,
                (vent + x[k + 1]) * 1e3,
                (vent + x[k + 1] + x[k + 2]) * 1e3
            )
        };
        let flights: Vec<String> = r.flights.iter().map(|f| format!("{:.3} m", f.apex_height)).collect();
        println!(
            "{feet}: {} runs, {:.1} s; best score {:.3}: flights {}; {} at {:.3} s, jump {:.3} m, torso {:.3} m tilted {:.1}°; jump window 0–{:.0} ms, knees {}; hips {}",
            state.evaluations,
            started.elapsed().as_secs_f64(),
            state.global_best_value,
            flights.join(", "),
            match (r.landing(), r.end_root_height < UP) {
                (None, _) => "never landed",
                (Some(LandingOutcome::Landed), true) => "at rest, collapsed",
                (Some(o), _) => o.name(),
            },
            r.end_time,
            r.jump_height,
            r.end_root_height,
            r.end_tilt.to_degrees(),
            x[0] * 1e3,
            ms(1),
            ms(4)
        );
    }
    Ok(())
}
