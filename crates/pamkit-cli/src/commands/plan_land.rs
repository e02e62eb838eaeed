//! `pamkit plan --goal land` and `--maneuver double-jump`: a squat jump of the target height,
//! two flights of the target heights, or (with a distance goal) a forward jump, at rest and
//! upright by a deadline, searched by simulation ([`pamkit::design::landing`]; the factor graph
//! plans only to the apex or the touchdown), written as schedule.toml, plan.json and the run
//! (`landing/`).

use crate::commands::simulate::write_run;
use crate::output::{OutDir, write_atomic, write_json};
use anyhow::{Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::description::scenario::schedule_toml;
use pamkit::design::landing::{LandGoal, LandPlan, LandSearch, OVERRUN, land_json, plan_job, plan_landing};
use pamkit::sim::{EndReason, PreparedJump, SimWorkspace, simulate};
use std::time::Instant;

/// Search, write and print the plan of `goal` into `out` (committed even if the goal is missed:
/// the closest attempt is worth a look).
pub fn run(job: &PreparedJump, goal: LandGoal, out: OutDir) -> Result<()> {
    let search = LandSearch::default();
    let stages = goal.flights() + usize::from(goal.distance.is_some());
    let pb = ProgressBar::new((stages * search.iterations) as u64);
    pb.set_style(
        ProgressStyle::with_template("searching {msg} [{bar:30}] {pos}/{len} swarm iterations at most")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let plan = plan_landing(job, &goal, &search, |s| {
        pb.set_position(((s.stage - 1) * search.iterations + s.iteration) as u64);
        pb.set_message(format!(
            "{} (stage {} of {}), best score {:.3}",
            s.kind.name(),
            s.stage,
            s.stages,
            s.best
        ));
        true
    });
    pb.finish_and_clear();
    let plan = plan?;
    let seconds = started.elapsed().as_secs_f64();
    write(job, &plan, seconds, &out)?;
    out.commit()?;
    print!("{}", summary(job, &plan, seconds));
    if !plan.met {
        bail!("{}", miss(&plan));
    }
    Ok(())
}

/// The valve schedules by actuator name.
fn named(job: &PreparedJump, plan: &LandPlan) -> Vec<(String, pamkit::pneumatics::ValveSchedule)> {
    let names = job.robot.actuation.actuators.iter().map(|a| a.name.clone());
    names.zip(plan.schedules.iter().cloned()).collect()
}

/// schedule.toml, plan.json and `landing/` (the best schedule's run, recorded).
fn write(job: &PreparedJump, plan: &LandPlan, seconds: f64, out: &OutDir) -> Result<()> {
    let dir = out.dir();
    let what = match (plan.goal.distance, plan.goal.heights.len()) {
        (Some(_), _) => "--goal distance=… --goal land",
        (None, 1) => "--goal land",
        _ => "--maneuver double-jump",
    };
    let sched = schedule_toml(
        &format!(
            "Valve schedule of `pamkit plan {what}` (use: pamkit simulate --schedule schedule.toml --end rest --time-limit {}s)",
            plan.goal.rest_by + OVERRUN
        ),
        &named(job, plan),
    );
    write_atomic(&dir.join("schedule.toml"), sched.as_bytes())?;
    let report = land_json(job, plan, seconds);
    write_json(&dir.join("plan.json"), &report)?;
    let recorded = plan_job(job, plan);
    let started = Instant::now();
    let res = simulate(&recorded, &mut SimWorkspace::new(&recorded.robot), true)?;
    let run_seconds = started.elapsed().as_secs_f64();
    let landing = dir.join("landing");
    std::fs::create_dir_all(&landing)?;
    write_run(&recorded, &res, run_seconds, &[], &|name| landing.join(name))
}

/// The text summary: the goal, the schedule and how the run ended.
fn summary(job: &PreparedJump, plan: &LandPlan, seconds: f64) -> String {
    let g = &plan.goal;
    let mut s = format!(
        "{} at rest and upright (torso ≥ {:.2} m) by {:.2} s: {}, in {:.1} s ({} runs)\n",
        goal_text(g),
        g.upright * job.robot.standing_height,
        g.rest_by,
        if plan.met { "found" } else { "not found" },
        seconds,
        plan.evaluations
    );
    for (name, sched) in named(job, plan) {
        let ev: Vec<String> = sched
            .events()
            .iter()
            .map(|e| format!("{} {:.1} ms", e.action.name(), e.time * 1e3))
            .collect();
        s.push_str(&format!("  {name:<8} {}\n", ev.join(", ")));
    }
    s.push_str(&format!("  {}\n", outcome(plan)));
    s.push_str(&format!(
        "  with the scenario's feet ({}); the factor graph does not model the landing, so every candidate was simulated\n",
        job.scenario.friction.describe()
    ));
    s
}

/// The goal in words: "land plan for a 0.150 m jump", "double-jump plan for 0.150 m then
/// 0.100 m" or "land plan for a 0.200 m forward jump".
fn goal_text(g: &LandGoal) -> String {
    let heights: Vec<String> = g.heights.iter().map(|h| format!("{h:.3} m")).collect();
    match (g.distance, heights.len()) {
        (Some(d), 0) => format!("land plan for a {d:.3} m forward jump"),
        (Some(d), _) => format!("land plan for a {d:.3} m forward jump {} high", heights[0]),
        (None, 1) => format!("land plan for a {} jump", heights[0]),
        _ => format!("double-jump plan for {}", heights.join(" then ")),
    }
}

/// How the best run went, in one line.
fn outcome(plan: &LandPlan) -> String {
    let r = &plan.result;
    let heights: Vec<String> = r.flights.iter().map(|f| format!("{:.3} m", f.apex_height)).collect();
    let jump = match heights.len() {
        0 => "no flight".to_string(),
        1 => format!("jumps {}", heights[0]),
        _ => format!("jumps {}", heights.join(", then ")),
    };
    let travel = r
        .flights
        .first()
        .and_then(|f| f.travel)
        .filter(|_| plan.goal.distance.is_some())
        .map_or(String::new(), |t| {
            format!(", travels {:.3} m by its first touchdown", t[0])
        });
    let end = match r.end {
        EndReason::Rest => "comes to rest",
        EndReason::Fell => "falls",
        EndReason::TimeLimit => "is still moving",
        other => other.name(),
    };
    format!(
        "{jump} ({} flight{}){travel}, then {end} at {:.3} s (torso {:.3} m high, tilted {:.1}°)",
        r.flights.len(),
        if r.flights.len() == 1 { "" } else { "s" },
        r.end_time,
        r.end_root_height,
        r.end_tilt.to_degrees()
    )
}

/// The error of a missed land goal: the closest schedule found.
fn miss(plan: &LandPlan) -> String {
    let g = &plan.goal;
    let heights: Vec<String> = g.heights.iter().map(|h| format!("{h:.3} m")).collect();
    let what = match g.distance {
        Some(d) => format!("a {d:.3} m forward jump (± {:.0} mm)", g.distance_tolerance * 1e3),
        None => format!("{} (each ± {:.0} mm)", heights.join(" then "), g.height_tolerance * 1e3),
    };
    format!(
        "no schedule found lands {what} at rest and upright by {:.2} s; the closest {}",
        g.rest_by,
        outcome(plan)
    )
}
