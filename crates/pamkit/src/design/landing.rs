//! The land goal (issue 19, beyond the thesis): a squat jump of a given height that comes to
//! rest upright by a deadline, using a vent and a re-inflation to catch the robot. The factor
//! graph plans only to the apex, so the schedule is searched by simulation instead: the
//! particle swarm of thesis §6.2 over the push's seal time and, per joint group (the knees;
//! every other muscle), a catch — vent, re-inflate, seal — each candidate run on the scenario's
//! feet to rest, a fall or the deadline plus [`OVERRUN`].

use super::pso::{Bound, PsoError, PsoSettings, PsoState, pso_run};
use crate::pneumatics::{ValveAction, ValveError, ValveSchedule};
use crate::sim::{EndCondition, EndReason, JumpResult, PreparedJump, SimError, SimWorkspace, simulate};
use serde_json::json;

/// How long a candidate runs past the deadline, s (so one that rests a little late still
/// scores by its rest time).
pub const OVERRUN: f64 = 0.5;

/// What the landing must do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandGoal {
    /// Jump height (the flight's apex torso height above standing), m.
    pub height: f64,
    /// How far the jump height may miss, m.
    pub height_tolerance: f64,
    /// Time by which the robot must be at rest (the scenario's rest rule), s.
    pub rest_by: f64,
    /// Least torso height at rest, as a fraction of the standing height (upright).
    pub upright: f64,
}

impl LandGoal {
    /// A jump of `height` m at rest upright by `rest_by` s: within 1 cm, the torso at least
    /// 80 % of the standing height.
    pub fn new(height: f64, rest_by: f64) -> Self {
        Self {
            height,
            height_tolerance: 0.01,
            rest_by,
            upright: 0.8,
        }
    }
}

/// The swarm's size and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandSearch {
    /// Particles.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
}

impl Default for LandSearch {
    /// 64 particles × 40 iterations (2560 runs; about 11 s on 2 cores for the built-in robot).
    fn default() -> Self {
        Self {
            particles: 64,
            iterations: 40,
            seed: 3,
        }
    }
}

/// Why a landing search could not run.
#[derive(Debug, thiserror::Error)]
pub enum LandError {
    /// A goal value is out of range.
    #[error("land goal: {0}")]
    Goal(String),
    /// The swarm's settings are invalid.
    #[error("land search")]
    Pso(#[from] PsoError),
    /// The best schedule's run could not be repeated.
    #[error("land search: the best schedule's run")]
    Simulation(#[from] SimError),
    /// A schedule could not be built.
    #[error("land search: a valve schedule")]
    Valve(#[from] ValveError),
}

/// The best schedule found.
#[derive(Debug, Clone)]
pub struct LandPlan {
    /// The goal searched for.
    pub goal: LandGoal,
    /// Per actuator (the job's order): its valve schedule.
    pub schedules: Vec<ValveSchedule>,
    /// The design: push seal time, then per group vent delay, re-inflation delay, seal delay, s.
    pub design: Vec<f64>,
    /// The best schedule's run to rest (not recorded).
    pub result: JumpResult,
    /// Whether it meets the goal ([`meets`]).
    pub met: bool,
    /// Its score ([`score`]; lower is better).
    pub score: f64,
    /// Runs simulated.
    pub evaluations: usize,
}

/// The design's bounds: the push's seal time (40–150 ms), then per group the vent's delay after
/// it (0–0.8 s), the re-inflation's after the vent (2–500 ms) and the seal's after that
/// (2–300 ms).
pub fn catch_bounds() -> Vec<Bound> {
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

/// The schedule of design `x` ([`catch_bounds`]) for a muscle of the knee group (`knee`) or the
/// other: inflate at 0, seal, vent, inflate, seal.
pub fn catch_schedule(x: &[f64], knee: bool) -> Result<ValveSchedule, ValveError> {
    let k = if knee { 1 } else { 4 };
    let vent = x[0] + x[k];
    ValveSchedule::from_pairs(&[
        (0.0, ValveAction::Inflate),
        (x[0], ValveAction::Seal),
        (vent, ValveAction::Vent),
        (vent + x[k + 1], ValveAction::Inflate),
        (vent + x[k + 1] + x[k + 2], ValveAction::Seal),
    ])
}

/// Whether a muscle belongs to the knee group: its joint's name starts with `knee`.
fn in_knee_group(joint: &str) -> bool {
    joint.starts_with("knee")
}

/// `job` with design `x`'s schedules, to rest (or a fall) by `rest_by + OVERRUN`.
fn candidate(job: &PreparedJump, x: &[f64], rest_by: f64) -> Result<PreparedJump, ValveError> {
    let mut j = job.clone();
    j.scenario.end = EndCondition::Rest;
    j.scenario.time_limit = rest_by + OVERRUN;
    for a in &mut j.robot.actuation.actuators {
        a.valve = catch_schedule(x, in_knee_group(&a.joint))?;
    }
    Ok(j)
}

/// `job` with `plan`'s schedules, run to rest as the search ran it (record it to write the run).
pub fn plan_job(job: &PreparedJump, plan: &LandPlan) -> Result<PreparedJump, ValveError> {
    candidate(job, &plan.design, plan.goal.rest_by)
}

/// Whether run `r` of a robot standing `standing` m high meets `goal`: one flight or more, the
/// first `goal.height` within the tolerance, at rest by `goal.rest_by` with the torso upright.
pub fn meets(goal: &LandGoal, r: &JumpResult, standing: f64) -> bool {
    let Some(first) = r.flights.first() else {
        return false;
    };
    r.end == EndReason::Rest
        && r.end_time <= goal.rest_by
        && r.end_root_height >= goal.upright * standing
        && (first.apex_height - goal.height).abs() <= goal.height_tolerance
}

/// The search's score of run `r` (lower is better): at rest and upright after a flight,
/// `10·|h − goal| + 0.5·t_rest + 10·(t_rest − deadline)⁺` (m and s as numbers); otherwise by how
/// far it got — 1010 + 100·(0.1 m − jump)⁺ without a flight that touched down, 110 + 10·(time
/// left) after a fall, 20 + 10·(upright − torso)⁺ while still moving, 15 + 10·(upright − torso)
/// at rest collapsed.
pub fn score(goal: &LandGoal, r: &JumpResult, standing: f64) -> f64 {
    let up = goal.upright * standing;
    let Some(first) = r.flights.first() else {
        return 1010.0 + 100.0 * (0.1 - r.jump_height).max(0.0);
    };
    if r.landing().is_none() {
        return 1010.0 + 100.0 * (0.1 - r.jump_height).max(0.0);
    }
    match r.end {
        EndReason::Rest if r.end_root_height >= up => {
            10.0 * (first.apex_height - goal.height).abs()
                + 0.5 * r.end_time
                + 10.0 * (r.end_time - goal.rest_by).max(0.0)
        }
        EndReason::Rest => 15.0 + 10.0 * (up - r.end_root_height),
        EndReason::Fell => 110.0 + 10.0 * (goal.rest_by + OVERRUN - r.end_time).max(0.0),
        _ => 20.0 + 10.0 * (up - r.end_root_height).max(0.0),
    }
}

/// Search `job`'s robot (its scenario: start, feet, rest rule; not its valves, which the
/// design replaces) for a schedule meeting `goal`; `on_iteration` runs after each swarm
/// iteration and returns false to stop early.
pub fn plan_landing(
    job: &PreparedJump,
    goal: &LandGoal,
    search: &LandSearch,
    on_iteration: impl FnMut(&PsoState) -> bool,
) -> Result<LandPlan, LandError> {
    if !(goal.height.is_finite() && goal.height > 0.0) {
        return Err(LandError::Goal(format!(
            "height {} m: expected a positive length",
            goal.height
        )));
    }
    if !(goal.rest_by.is_finite() && goal.rest_by > 0.0) {
        return Err(LandError::Goal(format!(
            "rest by {} s: expected a positive time",
            goal.rest_by
        )));
    }
    let standing = job.robot.standing_height;
    let settings = PsoSettings {
        particles: search.particles,
        iterations: search.iterations,
        seed: search.seed,
        ..PsoSettings::default()
    };
    let bounds = catch_bounds();
    let run = |sw: &mut SimWorkspace, x: &[f64]| -> Option<JumpResult> {
        simulate(&candidate(job, x, goal.rest_by).ok()?, sw, false).ok()
    };
    let state = pso_run(
        &settings,
        &bounds,
        None,
        &|| SimWorkspace::new(&job.robot),
        &|sw: &mut SimWorkspace, x: &[f64]| run(sw, x).map_or(f64::INFINITY, |r| score(goal, &r, standing)),
        on_iteration,
    )?;
    let design = state.best_design(&bounds);
    let best = candidate(job, &design, goal.rest_by)?;
    let result = simulate(&best, &mut SimWorkspace::new(&best.robot), false)?;
    Ok(LandPlan {
        goal: *goal,
        schedules: best.robot.actuation.actuators.iter().map(|a| a.valve.clone()).collect(),
        met: meets(goal, &result, standing),
        score: score(goal, &result, standing),
        design,
        result,
        evaluations: state.evaluations,
    })
}

/// `plan.json` of a land plan of `job`'s robot found in `seconds`: the goal, whether it is met,
/// how the best run ended, its valve events and the search.
pub fn land_json(job: &PreparedJump, plan: &LandPlan, seconds: f64) -> serde_json::Value {
    let r = &plan.result;
    let g = &plan.goal;
    let valves: Vec<_> = job
        .robot
        .actuation
        .actuators
        .iter()
        .zip(&plan.schedules)
        .map(|(a, s)| {
            let events: Vec<_> = s
                .events()
                .iter()
                .map(|e| json!({"time_s": e.time, "action": e.action.name()}))
                .collect();
            json!({"joint": a.name, "events": events})
        })
        .collect();
    json!({
        "goal": {"kind": "land", "height_m": g.height, "height_tolerance_m": g.height_tolerance,
                 "rest_by_s": g.rest_by, "upright_torso_m": g.upright * job.robot.standing_height},
        "met": plan.met,
        "jump_height_m": r.flights.first().map(|f| f.apex_height),
        "flights": r.flights.len(),
        "end": r.end.name(), "end_s": r.end_time, "torso_height_m": r.end_root_height,
        "tilt_deg": r.end_tilt.to_degrees(),
        "landing": r.landing().map(|o| o.name()),
        "valves": valves,
        "search": {"method": "particle swarm (thesis §6.2) over the push's seal time and a vent, re-inflation and seal per joint group, each run simulated to rest on the scenario's feet",
                   "evaluations": plan.evaluations, "score": plan.score, "seconds": seconds},
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_design_is_inflate_seal_vent_inflate_seal_per_group() {
        let x = [0.09, 0.02, 0.14, 0.25, 0.18, 0.06, 0.07];
        let knee = catch_schedule(&x, true).unwrap();
        let times: Vec<f64> = knee.events().iter().map(|e| e.time).collect();
        let want = [0.0, 0.09, 0.11, 0.25, 0.5];
        assert!(times.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{times:?}");
        let hip = catch_schedule(&x, false).unwrap();
        let times: Vec<f64> = hip.events().iter().map(|e| e.time).collect();
        let want = [0.0, 0.09, 0.27, 0.33, 0.40];
        assert!(times.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{times:?}");
        let actions: Vec<ValveAction> = hip.events().iter().map(|e| e.action).collect();
        use ValveAction::{Inflate, Seal, Vent};
        assert_eq!(actions, [Inflate, Seal, Vent, Inflate, Seal]);
        assert_eq!(catch_bounds().len(), x.len());
        assert!(in_knee_group("knee_l") && !in_knee_group("hip_r"));
    }
}
