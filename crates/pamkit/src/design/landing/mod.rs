//! The land goal (issue 19, beyond the thesis): a squat jump of a given height — or a double
//! jump, two flights of given heights, or a forward jump of a given torso travel — that comes
//! to rest upright by a deadline, using vents and re-inflations to push again and to catch the
//! robot. The factor graph plans only to the apex (a forward jump's to its touchdown), so the
//! schedule is searched by simulation instead, one stage at a time ([`plan_landing`]): the push,
//! then per later flight and for the landing a catch — vent, re-inflate, seal — each candidate
//! run on the scenario's feet to rest, a fall or the deadline plus [`OVERRUN`], each stage
//! stopping once it meets its part of the goal.

mod report;
mod search;

pub use report::land_json;
pub use search::plan_landing;

use super::pso::{Bound, PsoError};
use crate::pneumatics::{ValveAction, ValveError, ValveSchedule};
use crate::sim::{EndCondition, EndReason, JumpResult, PreparedJump, SimError};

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

/// A forward push's valve windows, s: each muscle opens 0–100 ms and stays open 20–150 ms.
pub const FORWARD_WINDOW: [[f64; 2]; 2] = [[0.0, 0.1], [0.02, 0.15]];

/// What the landing must do.
#[derive(Debug, Clone, PartialEq)]
pub struct LandGoal {
    /// Jump height of each flight in order (apex torso height above standing), m: one for a
    /// squat jump, two for a double jump; none or one for a forward jump.
    pub heights: Vec<f64>,
    /// A forward jump's torso travel along world x from its start to the first touchdown, m
    /// (negative: toward −x); `None` for jumps in place.
    pub distance: Option<f64>,
    /// How far each flight's jump height may miss, m.
    pub height_tolerance: f64,
    /// How far the travel may miss, m.
    pub distance_tolerance: f64,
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
            distance: None,
            height_tolerance: 0.01,
            distance_tolerance: 0.02,
            rest_by,
            upright: 0.8,
        }
    }

    /// A double jump, `first` then `second` m, at rest upright after the second by `rest_by`
    /// s: each flight within 2 cm (issue 19's double jump), the torso at least 80 % of standing.
    pub fn double(first: f64, second: f64, rest_by: f64) -> Self {
        Self {
            heights: vec![first, second],
            distance: None,
            height_tolerance: 0.02,
            distance_tolerance: 0.02,
            rest_by,
            upright: 0.8,
        }
    }

    /// A forward jump whose torso travels `distance` m by its touchdown (and, with `height`,
    /// jumps that high), at rest upright by `rest_by` s: the travel within 2 cm (issue 19's
    /// forward jump), the height within 1 cm, the torso at least 80 % of standing.
    pub fn forward(distance: f64, height: Option<f64>, rest_by: f64) -> Self {
        Self {
            heights: height.into_iter().collect(),
            distance: Some(distance),
            height_tolerance: 0.01,
            distance_tolerance: 0.02,
            rest_by,
            upright: 0.8,
        }
    }

    /// Flights the goal needs: one per height, at least one.
    pub fn flights(&self) -> usize {
        self.heights.len().max(1)
    }

    /// The largest miss of the flights' jump heights in run `r`, m (∞ with too few flights; 0
    /// for a goal without heights that flew).
    pub fn miss(&self, r: &JumpResult) -> f64 {
        if r.flights.len() < self.flights() {
            return f64::INFINITY;
        }
        self.heights
            .iter()
            .zip(&r.flights)
            .map(|(g, f)| (f.apex_height - g).abs())
            .fold(0.0, f64::max)
    }

    /// How far run `r`'s torso travel at its first touchdown misses the distance, m (0 for a
    /// jump in place; ∞ without a touchdown).
    pub fn travel_miss(&self, r: &JumpResult) -> f64 {
        let Some(d) = self.distance else {
            return 0.0;
        };
        r.flights
            .first()
            .and_then(|f| f.travel)
            .map_or(f64::INFINITY, |t| (t[0] - d).abs())
    }
}

/// The swarm's size and seed, for each stage the search places.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandSearch {
    /// Particles.
    pub particles: usize,
    /// Most iterations per stage (a stage stops once it meets its part of the goal).
    pub iterations: usize,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
}

impl Default for LandSearch {
    /// 64 particles × at most 40 iterations per stage.
    fn default() -> Self {
        Self {
            particles: 64,
            iterations: 40,
            seed: 3,
        }
    }
}

/// What a stage of the search places.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// A forward jump's push: every muscle's first window.
    Push,
    /// A catch after a liftoff that pushes the next flight.
    NextPush,
    /// The catch after the last liftoff, which lands the robot.
    Landing,
}

impl Stage {
    /// The stage in words, as a progress bar shows it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Push => "the push",
            Stage::NextPush => "the next push",
            Stage::Landing => "the landing",
        }
    }
}

/// Where a search stands, after each swarm iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandProgress {
    /// The swarm's stage: 1 … `stages` (the last is the landing).
    pub stage: usize,
    /// Swarm stages in all: one per flight, and a forward jump's push.
    pub stages: usize,
    /// What this stage places.
    pub kind: Stage,
    /// Iterations done in this stage's swarm.
    pub iteration: usize,
    /// The swarm's best score so far (this stage's objective; lower is better).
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
    /// The design, s: the push (a squat's seal time; a forward jump's opening and open time per
    /// muscle), then per catch and group (knees and others; a forward jump's every muscle) the
    /// vent's time after the previous flight's liftoff, the re-inflation's delay after the vent
    /// and the seal's after that.
    pub design: Vec<f64>,
    /// The best schedule's run to rest (not recorded).
    pub result: JumpResult,
    /// Whether it meets the goal ([`meets`]).
    pub met: bool,
    /// Its score ([`score`]; lower is better).
    pub score: f64,
    /// Runs scored: the push's bisection, the swarms' candidates, and the runs between stages
    /// (each stage also runs each new best once more to judge it; those are not counted).
    pub evaluations: usize,
}

/// The bounds of one catch of `groups` groups: per group the vent's time (0–0.8 s after the
/// previous liftoff or seal), the re-inflation's delay after the vent (2–500 ms) and the seal's
/// after that (2 ms to `seal_max` s).
fn catch_group_bounds(groups: usize, seal_max: f64) -> Vec<Bound> {
    let one = [
        Bound::linear(0.0, 0.8),
        Bound::linear(0.002, 0.5),
        Bound::linear(0.002, seal_max),
    ];
    (0..groups).flat_map(|_| one).collect()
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
    b.extend(catch_group_bounds(2, 0.3));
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
/// flights, each within the tolerance, the travel within its tolerance, then at rest by
/// `goal.rest_by` with the torso upright.
pub fn meets(goal: &LandGoal, r: &JumpResult, standing: f64) -> bool {
    r.end == EndReason::Rest
        && r.end_time <= goal.rest_by
        && r.end_root_height >= goal.upright * standing
        && goal.miss(r) <= goal.height_tolerance
        && goal.travel_miss(r) <= goal.distance_tolerance
}

/// The search's score of run `r` (lower is better): at rest and upright after the goal's
/// flights, `10·(miss + travel miss) + 0.5·t_rest + 10·(t_rest − deadline)⁺`
/// ([`LandGoal::miss`], [`LandGoal::travel_miss`]; m and s as numbers); otherwise by how far it
/// got — 1010 + 10·(flights short) + 100·(0.1 m − jump)⁺ short of the flights or without a
/// touchdown after one, 110 + 10·(time left) after a fall, 20 + 10·(upright − torso)⁺ while
/// still moving, 15 + 10·(upright − torso) at rest collapsed.
pub fn score(goal: &LandGoal, r: &JumpResult, standing: f64) -> f64 {
    let up = goal.upright * standing;
    let short = goal.flights().saturating_sub(r.flights.len());
    if short > 0 || r.landing().is_none() {
        return 1010.0 + 10.0 * short as f64 + 100.0 * (0.1 - r.jump_height).max(0.0);
    }
    match r.end {
        EndReason::Rest if r.end_root_height >= up => {
            10.0 * (goal.miss(r) + goal.travel_miss(r)) + 0.5 * r.end_time + 10.0 * (r.end_time - goal.rest_by).max(0.0)
        }
        EndReason::Rest => 15.0 + 10.0 * (up - r.end_root_height),
        EndReason::Fell => 110.0 + 10.0 * (goal.rest_by + OVERRUN - r.end_time).max(0.0),
        _ => 20.0 + 10.0 * (up - r.end_root_height).max(0.0),
    }
}

/// The objective of a stage that places flight `k` (0-based): the largest miss of the goal's
/// heights of flights 0…k, m; 10 + (flights short) without them.
fn flight_score(goal: &LandGoal, r: &JumpResult, k: usize) -> f64 {
    if r.flights.len() <= k {
        return 10.0 + (k + 1 - r.flights.len()) as f64;
    }
    goal.heights
        .iter()
        .take(k + 1)
        .zip(&r.flights)
        .map(|(g, f)| (f.apex_height - g).abs())
        .fold(0.0, f64::max)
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
    fn the_travel_miss_is_along_x_at_the_first_touchdown() {
        let ahead = LandGoal::forward(0.2, None, 1.5);
        let mut r = flown(&[0.25, -0.01]);
        assert_eq!(ahead.travel_miss(&r), f64::INFINITY, "no touchdown, no travel");
        r.flights[0].travel = Some([0.185, 0.3]);
        r.flights[1].travel = Some([0.2, 0.0]);
        assert!((ahead.travel_miss(&r) - 0.015).abs() < 1e-15);
        // Toward −x, and a jump in place, which has no travel to miss.
        assert!((LandGoal::forward(-0.185, None, 1.5).travel_miss(&r) - 0.37).abs() < 1e-15);
        assert_eq!(LandGoal::new(0.15, 1.5).travel_miss(&r), 0.0);
        // Without a height goal a forward jump needs one flight, and misses no height.
        assert_eq!((ahead.flights(), ahead.miss(&r)), (1, 0.0));
        assert_eq!(ahead.miss(&flown(&[])), f64::INFINITY);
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
