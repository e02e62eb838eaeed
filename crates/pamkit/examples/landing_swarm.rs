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
//! With `land` the swarm looks for issue 19's land case, a squat jump of `LAND_HEIGHT` that is
//! at rest and upright within `LAND_TIME`: the score above plus 10, or, for a run at rest and
//! up, 10 × |jump − 0.15 m| + 0.5 × (rest time, s) — a run meeting the case scores under 0.85.
//!
//! With `double-land` the double jump must also end at rest and up after its two flights (the
//! issue's "lands upright after the second"): the miss, plus 1 if it does not.
//!
//! The robot is the one as built, or with `stops` the one of `models/jumping_stops.toml`.
//!
//! `cargo run --release --example landing_swarm [landing|double|double-land|land] [particles] [iterations] [seed] [built|stops]`.

use pamkit::design::landing::{catch_bounds, catch_schedule};
use pamkit::design::pso::{PsoSettings, pso_run};
use pamkit::model::Robot;
use pamkit::sim::{
    EndCondition, EndReason, Friction, JumpResult, LandingOutcome, PreparedJump, Scenario, SimWorkspace, prepare,
    simulate,
};

/// Simulated time, s.
const TIME_LIMIT: f64 = 2.0;
/// Simulated time of a double jump that must land after its second flight, s.
const DOUBLE_TIME_LIMIT: f64 = 3.0;
/// The least torso height of a robot that counts as up, m (standing: 1.10 m; the default
/// crouch: 0.95 m).
const UP: f64 = 0.7;

/// `base` with the schedules of design `x` ([`catch_bounds`]), simulated (None if it fails).
fn run(base: &PreparedJump, sw: &mut SimWorkspace, x: &[f64]) -> Option<JumpResult> {
    let mut job = base.clone();
    for a in &mut job.robot.actuation.actuators {
        a.valve = catch_schedule(x, a.name.starts_with("knee")).ok()?;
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

/// The double jump that lands (issue 19): the larger miss of the two flights' heights, plus 1
/// unless the run ends at rest and up after exactly two flights (then it is the miss alone).
fn double_land_score(r: &JumpResult) -> f64 {
    let landed = r.flights.len() == 2 && r.end == EndReason::Rest && r.end_root_height >= UP;
    double_score(r) + if landed { 0.0 } else { 1.0 }
}

/// The land case's jump height, m, and the time by which it must be at rest, s.
const LAND_HEIGHT: f64 = 0.15;
const LAND_TIME: f64 = 1.5;

/// The land case's score (module docs).
fn land_score(r: &JumpResult) -> f64 {
    if r.end == EndReason::Rest && r.end_root_height >= UP && r.landing().is_some() {
        10.0 * (r.jump_height - LAND_HEIGHT).abs() + 0.5 * r.end_time
    } else {
        10.0 + score(r)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mode = std::env::args().nth(1);
    let time_limit = if mode.as_deref() == Some("double-land") {
        DOUBLE_TIME_LIMIT
    } else {
        TIME_LIMIT
    };
    let objective: fn(&JumpResult) -> f64 = match mode.as_deref() {
        None | Some("landing") => score,
        Some("double") => double_score,
        Some("land") => land_score,
        Some("double-land") => double_land_score,
        Some(other) => return Err(format!("{other:?}: expected landing, double, double-land or land").into()),
    };
    let arg = |i: usize, default: u64| std::env::args().nth(i).map_or(Ok(default), |s| s.parse::<u64>());
    let settings = PsoSettings {
        particles: usize::try_from(arg(2, 128)?)?,
        iterations: usize::try_from(arg(3, 80)?)?,
        seed: arg(4, 3)?,
        ..PsoSettings::default()
    };
    let robot = match std::env::args().nth(5).as_deref() {
        None | Some("built") => Robot::jumping_robot()?,
        Some("stops") => Robot::jumping_stops()?,
        Some(other) => return Err(format!("{other:?}: expected built or stops").into()),
    };
    let names: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    for (feet, friction) in [
        ("Coulomb μ = 0.9", Friction::Coulomb(0.9)),
        ("pinned", Friction::Pinned),
    ] {
        let mut scenario = Scenario::default_jump(&names);
        scenario.end = EndCondition::Rest;
        scenario.time_limit = time_limit;
        scenario.friction = friction;
        let base = prepare(&robot, &scenario)?;
        let started = std::time::Instant::now();
        let b = catch_bounds();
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
        let land_case = r.end == EndReason::Rest
            && r.end_root_height >= UP
            && r.end_time <= LAND_TIME
            && (r.jump_height - LAND_HEIGHT).abs() <= 0.01;
        println!(
            "{feet}: {} runs, {:.1} s; best score {:.3}: flights {}; {} at {:.3} s, jump {:.3} m, torso {:.3} m tilted {:.1}°; jump window 0–{:.0} ms, knees {}; hips {}; the land case ({LAND_HEIGHT} m ± 1 cm, at rest and up by {LAND_TIME} s) {}",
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
            ms(4),
            if land_case { "met" } else { "not met" }
        );
    }
    Ok(())
}
