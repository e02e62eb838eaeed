//! The land goal (issue 19, beyond the thesis): a squat jump of a given height — or a double
//! jump, two flights of given heights — that comes to rest upright by a deadline, using vents and
//! re-inflations to push again and to catch the robot. The factor graph plans only to the apex,
//! so the schedule is searched by simulation instead, one flight at a time: the push's seal time
//! by bisection on the first flight's height, then per later flight and for the landing a catch
//! — vent, re-inflate, seal, per joint group (the knees; every other muscle) — by the particle
//! swarm of thesis §6.2, each candidate run on the scenario's feet to rest, a fall or the
//! deadline plus [`OVERRUN`], each stage stopping once it meets its part of the goal.

use super::pso::{Bound, PsoError, PsoSettings, PsoState, pso_run};
use crate::pneumatics::{ValveAction, ValveError, ValveSchedule};
use crate::sim::{EndCondition, EndReason, JumpResult, PreparedJump, SimError, SimWorkspace, simulate};
use serde_json::json;

/// How long a candidate runs past the deadline, s (so one that rests a little late still
/// scores by its rest time).
pub const OVERRUN: f64 = 0.5;

/// The push's seal times the bisection searches, s (it inflates from 0).
pub const PUSH_SEAL: [f64; 2] = [0.04, 0.15];

/// The longest re-inflation of a staged catch, s (a second push from a landing needs more
/// than 0.3 s on the built-in robot's tank).
const CATCH_SEAL_MAX: f64 = 0.6;

/// Bisection steps on the push's seal time (0.11 s / 2¹⁶: under 2 µs).
const BISECTIONS: usize = 16;

/// What the landing must do.
#[derive(Debug, Clone, PartialEq)]
pub struct LandGoal {
    /// Jump height of each flight in order (apex torso height above standing), m: one for a
    /// squat jump, two for a double jump.
    pub heights: Vec<f64>,
    /// How far each flight's jump height may miss, m.
    pub height_tolerance: f64,
    /// Time by which the robot must be at rest after its last flight (the scenario's rest
    /// rule), s.
    pub rest_by: f64,
    /// Least torso height at rest, as a fraction of the standing height (upright).
    pub upright: f64,
}

impl LandGoal {
    /// A jump of `height` m at rest upright by `rest_by` s: within 1 cm, the torso at least
    /// 80 % of the standing height.
    pub fn new(height: f64, rest_by: f64) -> Self {
        Self {
            heights: vec![height],
            height_tolerance: 0.01,
            rest_by,
            upright: 0.8,
        }
    }

    /// A double jump, `first` then `second` m, at rest upright after the second by `rest_by`
    /// s: each flight within 2 cm (issue 19's double jump), the torso at least 80 % of standing.
    pub fn double(first: f64, second: f64, rest_by: f64) -> Self {
        Self {
            heights: vec![first, second],
            height_tolerance: 0.02,
            rest_by,
            upright: 0.8,
        }
    }

    /// The largest miss of the flights' jump heights in run `r`, m (∞ with too few flights).
    pub fn miss(&self, r: &JumpResult) -> f64 {
        if r.flights.len() < self.heights.len() {
            return f64::INFINITY;
        }
        self.heights
            .iter()
            .zip(&r.flights)
            .map(|(g, f)| (f.apex_height - g).abs())
            .fold(0.0, f64::max)
    }
}

/// The swarm's size and seed, for each catch the search places.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandSearch {
    /// Particles.
    pub particles: usize,
    /// Most iterations per catch (a catch stops once it meets its part of the goal).
    pub iterations: usize,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
}

impl Default for LandSearch {
    /// 64 particles × at most 40 iterations per catch.
    fn default() -> Self {
        Self {
            particles: 64,
            iterations: 40,
            seed: 3,
        }
    }
}

/// Where a search stands, after each swarm iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandProgress {
    /// The catch being searched: 1 … `catches` (the last is the landing).
    pub catch: usize,
    /// Catches in all: one per flight.
    pub catches: usize,
    /// Iterations done in this catch's swarm.
    pub iteration: usize,
    /// The swarm's best score so far (this catch's objective; lower is better).
    pub best: f64,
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
    /// The design: the push's seal time, then per catch and group (knees, others) the vent's
    /// time after the previous flight's liftoff, the re-inflation's delay after the vent and the
    /// seal's after that, s.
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

/// The bounds of one catch: per group the vent's time (0–0.8 s after the previous liftoff or
/// seal), the re-inflation's delay after the vent (2–500 ms) and the seal's after that (2 ms to
/// `seal_max` s).
fn catch_group_bounds(seal_max: f64) -> Vec<Bound> {
    let one = [
        Bound::linear(0.0, 0.8),
        Bound::linear(0.002, 0.5),
        Bound::linear(0.002, seal_max),
    ];
    one.iter().chain(&one).copied().collect()
}

/// The events of a catch `y` (vent at `after + y[0]`, inflate `y[1]` later, seal `y[2]` after
/// that) appended to `events`.
fn with_catch(events: &[(f64, ValveAction)], after: f64, y: &[f64]) -> Vec<(f64, ValveAction)> {
    let vent = after + y[0];
    let mut e = events.to_vec();
    e.extend([
        (vent, ValveAction::Vent),
        (vent + y[1], ValveAction::Inflate),
        (vent + y[1] + y[2], ValveAction::Seal),
    ]);
    e
}

/// The one-shot design of the `landing_swarm` example: the push's seal time (40–150 ms), then per
/// group (knees, others) the vent's delay after it (0–0.8 s), the re-inflation's after the vent
/// (2–500 ms) and the seal's after that (2–300 ms).
pub fn catch_bounds() -> Vec<Bound> {
    let mut b = vec![Bound::linear(PUSH_SEAL[0], PUSH_SEAL[1])];
    b.extend(catch_group_bounds(0.3));
    b
}

/// The schedule of design `x` ([`catch_bounds`]) for a muscle of the knee group (`knee`) or the
/// other: inflate at 0, seal, vent, inflate, seal.
pub fn catch_schedule(x: &[f64], knee: bool) -> Result<ValveSchedule, ValveError> {
    let k = if knee { 1 } else { 4 };
    let push = [(0.0, ValveAction::Inflate), (x[0], ValveAction::Seal)];
    ValveSchedule::from_pairs(&with_catch(&push, x[0], &x[k..k + 3]))
}

/// Whether a muscle belongs to the knee group: its joint's name starts with `knee`.
fn in_knee_group(joint: &str) -> bool {
    joint.starts_with("knee")
}

/// The events of the two groups (knees, others).
type GroupEvents = [Vec<(f64, ValveAction)>; 2];

/// `job` with the groups' events, ended by `end` at `time_limit`.
fn with_events(
    job: &PreparedJump,
    groups: &GroupEvents,
    end: EndCondition,
    time_limit: f64,
) -> Result<PreparedJump, ValveError> {
    let mut j = job.clone();
    j.scenario.end = end;
    j.scenario.time_limit = time_limit;
    for a in &mut j.robot.actuation.actuators {
        let g = if in_knee_group(&a.joint) { 0 } else { 1 };
        a.valve = ValveSchedule::from_pairs(&groups[g])?;
    }
    Ok(j)
}

/// `job` with `plan`'s schedules, run to rest as the search ran it (record it to write the run).
pub fn plan_job(job: &PreparedJump, plan: &LandPlan) -> PreparedJump {
    let mut j = job.clone();
    j.scenario.end = EndCondition::Rest;
    j.scenario.time_limit = plan.goal.rest_by + OVERRUN;
    for (a, s) in j.robot.actuation.actuators.iter_mut().zip(&plan.schedules) {
        a.valve = s.clone();
    }
    j
}

/// Whether run `r` of a robot standing `standing` m high meets `goal`: at least the goal's
/// flights, each within the tolerance, then at rest by `goal.rest_by` with the torso upright.
pub fn meets(goal: &LandGoal, r: &JumpResult, standing: f64) -> bool {
    r.end == EndReason::Rest
        && r.end_time <= goal.rest_by
        && r.end_root_height >= goal.upright * standing
        && goal.miss(r) <= goal.height_tolerance
}

/// The search's score of run `r` (lower is better): at rest and upright after the goal's
/// flights, `10·miss + 0.5·t_rest + 10·(t_rest − deadline)⁺` (miss: [`LandGoal::miss`]; m and s
/// as numbers); otherwise by how far it got — 1010 + 10·(flights short) + 100·(0.1 m − jump)⁺
/// short of the flights or without a touchdown after one, 110 + 10·(time left) after a fall,
/// 20 + 10·(upright − torso)⁺ while still moving, 15 + 10·(upright − torso) at rest collapsed.
pub fn score(goal: &LandGoal, r: &JumpResult, standing: f64) -> f64 {
    let up = goal.upright * standing;
    let short = goal.heights.len().saturating_sub(r.flights.len());
    if short > 0 || r.landing().is_none() {
        return 1010.0 + 10.0 * short as f64 + 100.0 * (0.1 - r.jump_height).max(0.0);
    }
    match r.end {
        EndReason::Rest if r.end_root_height >= up => {
            10.0 * goal.miss(r) + 0.5 * r.end_time + 10.0 * (r.end_time - goal.rest_by).max(0.0)
        }
        EndReason::Rest => 15.0 + 10.0 * (up - r.end_root_height),
        EndReason::Fell => 110.0 + 10.0 * (goal.rest_by + OVERRUN - r.end_time).max(0.0),
        _ => 20.0 + 10.0 * (up - r.end_root_height).max(0.0),
    }
}

/// The objective of a catch that places flight `k` (0-based, not the last): the largest miss of
/// flights 0…k, m; 10 + (flights short) without them.
fn flight_score(goal: &LandGoal, r: &JumpResult, k: usize) -> f64 {
    if r.flights.len() <= k {
        return 10.0 + (k + 1 - r.flights.len()) as f64;
    }
    goal.heights[..=k]
        .iter()
        .zip(&r.flights)
        .map(|(g, f)| (f.apex_height - g).abs())
        .fold(0.0, f64::max)
}

/// Search `job`'s robot (its scenario: start, feet, rest rule; not its valves, which the
/// design replaces) for a schedule meeting `goal`, one flight at a time (module docs); a catch
/// whose best run makes no further flight ends the search there. `on_iteration` runs after each
/// swarm iteration and returns false to stop the search.
pub fn plan_landing(
    job: &PreparedJump,
    goal: &LandGoal,
    search: &LandSearch,
    mut on_iteration: impl FnMut(&LandProgress) -> bool,
) -> Result<LandPlan, LandError> {
    if goal.heights.is_empty() {
        return Err(LandError::Goal("no flight: expected at least one jump height".into()));
    }
    for (k, h) in goal.heights.iter().enumerate() {
        if !(h.is_finite() && *h > 0.0) {
            return Err(LandError::Goal(format!(
                "flight {} height {h} m: expected a positive length",
                k + 1
            )));
        }
    }
    if !(goal.rest_by.is_finite() && goal.rest_by > 0.0) {
        return Err(LandError::Goal(format!(
            "rest by {} s: expected a positive time",
            goal.rest_by
        )));
    }
    let settings = PsoSettings {
        particles: search.particles,
        iterations: search.iterations,
        seed: search.seed,
        ..PsoSettings::default()
    };
    settings.validate()?;
    let standing = job.robot.standing_height;
    let limit = goal.rest_by + OVERRUN;
    let mut sw = SimWorkspace::new(&job.robot);
    let mut evaluations = 0;
    // The push: inflate from 0, seal where the first flight reaches its height (the height
    // rises with the seal time; out of reach, the nearer bound).
    let push = |seal: f64| -> GroupEvents {
        let e = vec![(0.0, ValveAction::Inflate), (seal, ValveAction::Seal)];
        [e.clone(), e]
    };
    let first = |r: Result<JumpResult, LandError>| r.ok().and_then(|r| r.flights.first().map(|f| f.apex_height));
    let (mut lo, mut hi) = (PUSH_SEAL[0], PUSH_SEAL[1]);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        evaluations += 1;
        if first(simulate_groups(job, &mut sw, &push(mid), EndCondition::Apex, limit)).unwrap_or(0.0) < goal.heights[0]
        {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let seal = 0.5 * (lo + hi);
    let mut design = vec![seal];
    let mut groups = push(seal);
    let mut result = simulate_groups(job, &mut sw, &groups, EndCondition::Rest, limit)?;
    evaluations += 1;
    let bounds = catch_group_bounds(CATCH_SEAL_MAX);
    let catches = goal.heights.len();
    let mut stopped = false;
    for catch in 1..=catches {
        // The catch after flight `catch - 1`'s liftoff: it pushes flight `catch` or, last, lands.
        let Some(liftoff) = result.flights.get(catch - 1).map(|f| f.liftoff) else {
            break;
        };
        if stopped {
            break;
        }
        let landing = catch == catches;
        let objective = |r: &JumpResult| {
            if landing {
                score(goal, r, standing)
            } else {
                flight_score(goal, r, catch)
            }
        };
        // The landing's catch need not place the flights closer than the earlier stages did.
        let reach = (0.5 * goal.height_tolerance).max(flight_score(goal, &result, catch - 1));
        let done = |r: &JumpResult| {
            if landing {
                meets(goal, r, standing) && goal.miss(r) <= reach
            } else {
                flight_score(goal, r, catch) <= 0.5 * goal.height_tolerance
            }
        };
        let base = groups.clone();
        let extend = |y: &[f64]| -> GroupEvents {
            [
                with_catch(&base[0], liftoff, &y[..3]),
                with_catch(&base[1], liftoff, &y[3..]),
            ]
        };
        let eval = |w: &mut SimWorkspace, y: &[f64]| {
            simulate_groups(job, w, &extend(y), EndCondition::Rest, limit).map_or(f64::INFINITY, |r| objective(&r))
        };
        let mut best_value = f64::INFINITY;
        let state = pso_run(
            &settings,
            &bounds,
            None,
            &|| SimWorkspace::new(&job.robot),
            &eval,
            |s: &PsoState| {
                let progress = LandProgress {
                    catch,
                    catches,
                    iteration: s.iteration,
                    best: s.global_best_value,
                };
                if !on_iteration(&progress) {
                    stopped = true;
                    return false;
                }
                if s.global_best_value < best_value {
                    best_value = s.global_best_value;
                    let best = simulate_groups(
                        job,
                        &mut sw,
                        &extend(&s.best_design(&bounds)),
                        EndCondition::Rest,
                        limit,
                    );
                    return !best.is_ok_and(|r| done(&r));
                }
                true
            },
        )?;
        evaluations += state.evaluations;
        let y = state.best_design(&bounds);
        design.extend(&y);
        groups = extend(&y);
        result = simulate_groups(job, &mut sw, &groups, EndCondition::Rest, limit)?;
    }
    let best = with_events(job, &groups, EndCondition::Rest, limit)?;
    Ok(LandPlan {
        goal: goal.clone(),
        schedules: best.robot.actuation.actuators.iter().map(|a| a.valve.clone()).collect(),
        met: meets(goal, &result, standing),
        score: score(goal, &result, standing),
        design,
        result,
        evaluations,
    })
}

/// `job` with `groups`' events simulated until `end` or `limit` s (not recorded).
fn simulate_groups(
    job: &PreparedJump,
    sw: &mut SimWorkspace,
    groups: &GroupEvents,
    end: EndCondition,
    limit: f64,
) -> Result<JumpResult, LandError> {
    Ok(simulate(&with_events(job, groups, end, limit)?, sw, false)?)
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
    let flights: Vec<_> = r
        .flights
        .iter()
        .map(|f| json!({"liftoff_s": f.liftoff, "apex_s": f.apex_time, "jump_height_m": f.apex_height, "touchdown_s": f.touchdown}))
        .collect();
    json!({
        "goal": {"kind": if g.heights.len() == 2 { "double-jump" } else { "land" },
                 "heights_m": g.heights, "height_tolerance_m": g.height_tolerance,
                 "rest_by_s": g.rest_by, "upright_torso_m": g.upright * job.robot.standing_height},
        "met": plan.met,
        "jump_height_m": r.flights.first().map(|f| f.apex_height),
        "height_miss_m": Some(g.miss(r)).filter(|m| m.is_finite()),
        "flights": flights,
        "end": r.end.name(), "end_s": r.end_time, "torso_height_m": r.end_root_height,
        "tilt_deg": r.end_tilt.to_degrees(),
        "landing": r.landing().map(|o| o.name()),
        "valves": valves,
        "search": {"method": "bisection of the push's seal time on the first flight's height, then per flight a particle swarm (thesis §6.2) over a vent, re-inflation and seal per joint group — the next flight's push, or the last flight's catch — each run simulated to rest on the scenario's feet",
                   "evaluations": plan.evaluations, "score": plan.score, "seconds": seconds},
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Flight;

    fn flown(heights: &[f64]) -> JumpResult {
        let mut r = JumpResult::empty();
        r.flights = heights
            .iter()
            .map(|&h| Flight {
                liftoff: 0.0,
                apex_time: 0.0,
                apex_height: h,
                touchdown: None,
                travel: None,
            })
            .collect();
        r
    }

    #[test]
    fn the_miss_is_the_worst_flight_and_too_few_flights_miss_by_infinity() {
        let goal = LandGoal::double(0.15, 0.10, 3.0);
        assert_eq!(goal.miss(&flown(&[0.15])), f64::INFINITY);
        assert!((goal.miss(&flown(&[0.16, 0.07])) - 0.03).abs() < 1e-15);
        // A later hop does not count against the goal's flights.
        assert!((goal.miss(&flown(&[0.14, 0.105, -0.03])) - 0.01).abs() < 1e-15);
        // Placing flight k counts flights 0…k only; short of it, 10 and more.
        assert!((flight_score(&goal, &flown(&[0.16, 0.07]), 0) - 0.01).abs() < 1e-15);
        assert!((flight_score(&goal, &flown(&[0.16, 0.07]), 1) - 0.03).abs() < 1e-15);
        assert_eq!(flight_score(&goal, &flown(&[0.16]), 1), 11.0);
        // Short of the goal's flights scores above every landing.
        assert!(score(&goal, &flown(&[0.15]), 1.1) >= 1010.0);
    }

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
