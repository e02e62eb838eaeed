//! Can the built-in robot, with Coulomb feet (μ = 0.9), jump forward or jump twice? Random
//! valve schedules simulated to rest, each run's flights read from `JumpResult::flights`:
//!
//! - **forward**: each side's muscles (knee and hip) get their own window, so the two legs
//!   push differently; the torso's horizontal travel at touchdown, by band, and how the runs
//!   ended (issue 19's forward jump: 0.20 m of travel, landing upright);
//! - **double**: every muscle inflates for the jump, vents and inflates again (before or after
//!   the landing) and seals; the runs that fly twice, nearest first to a 0.15 m then 0.10 m pair
//!   of jumps (issue 19's double jump: each within 2 cm, landing upright after the second).
//!
//! `cargo run --release --example maneuver_search [schedules] [seed]`.

use pamkit::model::Robot;
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{EndCondition, JumpResult, LandingOutcome, PreparedJump, Scenario, SimWorkspace, prepare, simulate};
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

/// `base` with each muscle's schedule from `pick(muscle name)`, simulated (None if it fails).
fn run(base: &PreparedJump, sw: &mut SimWorkspace, pick: &dyn Fn(&str) -> Option<ValveSchedule>) -> Option<JumpResult> {
    let mut job = base.clone();
    for a in &mut job.robot.actuation.actuators {
        a.valve = pick(&a.name)?;
    }
    simulate(&job, sw, false).ok()
}

/// How a run ended, for the tables.
fn ending(r: &JumpResult) -> &'static str {
    r.landing().map_or("never landed", LandingOutcome::name)
}

/// The largest slide of any foot, mm.
fn slid_mm(r: &JumpResult) -> f64 {
    r.largest_slide() * 1e3
}

fn forward(base: &PreparedJump, n: usize, rng: &mut rand_chacha::ChaCha8Rng) {
    // (open, close) of the right and the left side, s.
    let mut side = || {
        let open = rng.random_range(0.0..0.05);
        (open, open + rng.random_range(0.03..0.2))
    };
    let draws: Vec<((f64, f64), (f64, f64))> = (0..n).map(|_| (side(), side())).collect();
    let started = std::time::Instant::now();
    let runs: Vec<_> = draws
        .par_iter()
        .map_init(
            || SimWorkspace::new(&base.robot),
            |sw, &(r, l)| {
                let pick = |name: &str| {
                    let (o, c) = if name.ends_with("_l") { l } else { r };
                    ValveSchedule::from_pairs(&[(o, ValveAction::Inflate), (c, ValveAction::Seal)]).ok()
                };
                run(base, sw, &pick).map(|res| (r, l, res))
            },
        )
        .collect();
    let runs: Vec<_> = runs.into_iter().flatten().collect();
    println!(
        "forward: {n} schedules (each side's window on its own), {:.1} s, {} simulated",
        started.elapsed().as_secs_f64(),
        runs.len()
    );
    println!("| torso travel at touchdown m | runs | landed at rest | fell | still moving | least slide mm |");
    println!("|---|---|---|---|---|---|");
    let travel = |r: &JumpResult| r.flights.first().and_then(|f| f.travel).map_or(0.0, |[x, _]| x.abs());
    for (lo, hi) in [
        (0.0, 0.05),
        (0.05, 0.1),
        (0.1, 0.15),
        (0.15, 0.25),
        (0.25, f64::INFINITY),
    ] {
        let band: Vec<_> = runs
            .iter()
            .filter(|(_, _, r)| r.flights.first().is_some_and(|f| f.touchdown.is_some()))
            .filter(|(_, _, r)| (lo..hi).contains(&travel(r)))
            .collect();
        let of = |o: LandingOutcome| band.iter().filter(|(_, _, r)| r.landing() == Some(o)).count();
        let least = band.iter().map(|(_, _, r)| slid_mm(r)).fold(f64::INFINITY, f64::min);
        println!(
            "| {lo:.2}–{hi:.2} | {} | {} | {} | {} | {} |",
            band.len(),
            of(LandingOutcome::Landed),
            of(LandingOutcome::Fallen),
            of(LandingOutcome::Moving),
            if least.is_finite() {
                format!("{least:.1}")
            } else {
                "–".into()
            }
        );
    }
    let mut near: Vec<_> = runs
        .iter()
        .filter(|(_, _, r)| r.flights.first().is_some_and(|f| f.touchdown.is_some()))
        .collect();
    near.sort_by(|a, b| (travel(&a.2) - 0.2).abs().total_cmp(&(travel(&b.2) - 0.2).abs()));
    println!("nearest to 0.20 m of travel:");
    for (r, l, res) in near.iter().take(3) {
        println!(
            "  travel {:.3} m, jump {:.3} m, {} at {:.3} s (torso {:.3} m, tilted {:.0}°), slid {:.1} mm: right {:.0}–{:.0} ms, left {:.0}–{:.0} ms",
            travel(res),
            res.jump_height,
            ending(res),
            res.end_time,
            res.end_root_height,
            res.end_tilt.to_degrees(),
            slid_mm(res),
            r.0 * 1e3,
            r.1 * 1e3,
            l.0 * 1e3,
            l.1 * 1e3
        );
    }
}

fn double(base: &PreparedJump, n: usize, rng: &mut rand_chacha::ChaCha8Rng) {
    // Jump close, vent, second inflation and seal, s.
    let draws: Vec<[f64; 4]> = (0..n)
        .map(|_| {
            let close = rng.random_range(0.03..0.12);
            let vent = close + rng.random_range(0.0..0.8);
            let again = vent + rng.random_range(0.0..0.6);
            [close, vent, again, again + rng.random_range(0.01..0.3)]
        })
        .collect();
    let started = std::time::Instant::now();
    let runs: Vec<_> = draws
        .par_iter()
        .map_init(
            || SimWorkspace::new(&base.robot),
            |sw, &[c, v, i, s]| {
                let pick = |_: &str| {
                    ValveSchedule::from_pairs(&[
                        (0.0, ValveAction::Inflate),
                        (c, ValveAction::Seal),
                        (v, ValveAction::Vent),
                        (i, ValveAction::Inflate),
                        (s, ValveAction::Seal),
                    ])
                    .ok()
                };
                run(base, sw, &pick).map(|res| ([c, v, i, s], res))
            },
        )
        .collect();
    let runs: Vec<_> = runs.into_iter().flatten().collect();
    let twice: Vec<_> = runs.iter().filter(|(_, r)| r.flights.len() >= 2).collect();
    let of = |o: LandingOutcome| twice.iter().filter(|(_, r)| r.landing() == Some(o)).count();
    println!(
        "double: {n} schedules (jump, vent, inflate again, seal), {:.1} s, {} simulated: {} fly twice ({} of them at rest after, {} fell, {} still moving)",
        started.elapsed().as_secs_f64(),
        runs.len(),
        twice.len(),
        of(LandingOutcome::Landed),
        of(LandingOutcome::Fallen),
        of(LandingOutcome::Moving)
    );
    let miss = |r: &JumpResult| {
        (r.flights[0].apex_height - 0.15)
            .abs()
            .max((r.flights[1].apex_height - 0.10).abs())
    };
    let mut near = twice.clone();
    near.sort_by(|a, b| miss(&a.1).total_cmp(&miss(&b.1)));
    println!("nearest to 0.15 m then 0.10 m:");
    for (t, r) in near.iter().take(5) {
        println!(
            "  jumps {:.3} m then {:.3} m, {} at {:.3} s (torso {:.3} m), slid {:.1} mm: close {:.0}, vent {:.0}, inflate {:.0}, seal {:.0} ms",
            r.flights[0].apex_height,
            r.flights[1].apex_height,
            ending(r),
            r.end_time,
            r.end_root_height,
            slid_mm(r),
            t[0] * 1e3,
            t[1] * 1e3,
            t[2] * 1e3,
            t[3] * 1e3
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args().nth(1).map_or(Ok(2000), |s| s.parse())?;
    let seed: u64 = std::env::args().nth(2).map_or(Ok(1), |s| s.parse())?;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.end = EndCondition::Rest;
    scenario.time_limit = 2.5;
    let base = prepare(&robot, &scenario)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    forward(&base, n, &mut rng);
    double(&base, n, &mut rng);
    Ok(())
}
