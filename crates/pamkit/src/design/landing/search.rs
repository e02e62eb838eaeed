//! The staged search of a land goal: the push (bisected for a jump in place, a swarm over every
//! muscle's window for a forward jump), then one catch per flight by the §6.2 swarm, each stage
//! stopping once its best run meets its part of the goal.

use super::{
    BISECTIONS, CATCH_SEAL_MAX, FORWARD_WINDOW, LandError, LandGoal, LandPlan, LandProgress, LandSearch, PUSH_SEAL,
    Stage, catch_group_bounds, flight_score, in_knee_group, meets, score, with_catch,
};
use crate::design::pso::{Bound, PsoSettings, PsoState, pso_run};
use crate::pneumatics::{ValveAction, ValveSchedule};
use crate::sim::{EndCondition, EndReason, JumpResult, PreparedJump, SimWorkspace, simulate};

/// Each group's valve events, in time order.
type GroupEvents = Vec<Vec<(f64, ValveAction)>>;

/// The largest torso tilt at a forward jump's touchdown that its push may leave, rad (1°).
const TOUCHDOWN_TILT: f64 = std::f64::consts::PI / 180.0;

/// A landing whose feet slide less than this in the whole run ends its stage at once, m.
const STILL_FEET: f64 = 0.002;

/// Iterations the landing's swarm goes on after its best first meets the goal, looking for one
/// whose feet slide less than [`STILL_FEET`].
const LANDING_PATIENCE: usize = 5;

/// How a stage's best run stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    /// Not yet there.
    Short,
    /// Meets the stage's goal; the stage may look a little longer for a better one.
    Met,
    /// Good enough to end the stage now.
    Done,
}

/// One stage of the search: what it places and how it judges runs.
struct StageSpec<'a> {
    /// 1-based stage, and what it places.
    stage: usize,
    kind: Stage,
    /// A design's valve events.
    design: &'a (dyn Fn(&[f64]) -> GroupEvents + Sync),
    /// Where its runs end.
    end: EndCondition,
    /// A run's score (lower is better).
    objective: &'a (dyn Fn(&JumpResult) -> f64 + Sync),
    /// A best run's verdict.
    verdict: &'a (dyn Fn(&JumpResult) -> Verdict + Sync),
}

/// The job, how its muscles group, and the run's time limit.
struct Runner<'a> {
    job: &'a PreparedJump,
    /// Per actuator, its group: knees 0 and others 1 for a jump in place; a forward jump's
    /// muscles each their own.
    group_of: Vec<usize>,
    groups: usize,
    limit: f64,
}

impl Runner<'_> {
    /// `groups`' events simulated until `end` or the limit (not recorded).
    fn run(&self, sw: &mut SimWorkspace, groups: &GroupEvents, end: EndCondition) -> Result<JumpResult, LandError> {
        Ok(simulate(&self.job_with(groups, end)?, sw, false)?)
    }

    /// The job with `groups`' events, ended by `end` at the limit.
    fn job_with(&self, groups: &GroupEvents, end: EndCondition) -> Result<PreparedJump, LandError> {
        let mut j = self.job.clone();
        j.scenario.end = end;
        j.scenario.time_limit = self.limit;
        for (a, &g) in j.robot.actuation.actuators.iter_mut().zip(&self.group_of) {
            a.valve = ValveSchedule::from_pairs(&groups[g])?;
        }
        Ok(j)
    }
}

/// One stage's swarm over `bounds`, of `stages` in all: it ends when a new best's verdict is
/// [`Verdict::Done`], [`LANDING_PATIENCE`] iterations after the first [`Verdict::Met`], or when
/// the swarm is spent. Returns the best design (the latest best that met the goal, if the
/// final best does not), the runs it took and whether `on_iteration` stopped the search.
fn swarm_stage(
    runner: &Runner<'_>,
    settings: &PsoSettings,
    bounds: &[Bound],
    (spec, stages): (&StageSpec<'_>, usize),
    on_iteration: &mut dyn FnMut(&LandProgress) -> bool,
) -> Result<(Vec<f64>, usize, bool), LandError> {
    let job = runner.job;
    let eval = |w: &mut SimWorkspace, y: &[f64]| {
        runner
            .run(w, &(spec.design)(y), spec.end)
            .map_or(f64::INFINITY, |r| (spec.objective)(&r))
    };
    let mut sw = SimWorkspace::new(&job.robot);
    let mut best_value = f64::INFINITY;
    let mut met_at = None;
    // The latest best that met the goal: a later best may score lower without meeting it
    // (e.g. resting sooner with the height a little further off).
    let mut kept: Option<Vec<f64>> = None;
    let mut best_meets = false;
    let mut stopped = false;
    let state = pso_run(
        settings,
        bounds,
        None,
        &|| SimWorkspace::new(&job.robot),
        &eval,
        |s: &PsoState| {
            let p = LandProgress {
                stage: spec.stage,
                stages,
                kind: spec.kind,
                iteration: s.iteration,
                best: s.global_best_value,
            };
            if !on_iteration(&p) {
                stopped = true;
                return false;
            }
            if s.global_best_value < best_value {
                best_value = s.global_best_value;
                let design = s.best_design(bounds);
                let verdict = runner
                    .run(&mut sw, &(spec.design)(&design), spec.end)
                    .map_or(Verdict::Short, |r| (spec.verdict)(&r));
                best_meets = verdict != Verdict::Short;
                if best_meets {
                    kept = Some(design);
                }
                match verdict {
                    Verdict::Done => return false,
                    Verdict::Met => {
                        met_at.get_or_insert(s.iteration);
                    }
                    Verdict::Short => {}
                }
            }
            met_at.is_none_or(|at| s.iteration < at + LANDING_PATIENCE)
        },
    )?;
    let best = match kept {
        Some(design) if !best_meets => design,
        _ => state.best_design(bounds),
    };
    Ok((best, state.evaluations, stopped))
}

/// `events` up to time `t`, s, with the valve sealed there if it was still open (inflating or
/// venting).
fn sealed_by(events: &[(f64, ValveAction)], t: f64) -> Vec<(f64, ValveAction)> {
    let mut kept: Vec<(f64, ValveAction)> = events.iter().copied().filter(|e| e.0 < t).collect();
    if kept.last().is_some_and(|e| e.1 != ValveAction::Seal) {
        kept.push((t, ValveAction::Seal));
    }
    kept
}

/// Checks `goal`'s values: positive heights (at least one without a distance, at most one with
/// it), a non-zero finite distance, a positive deadline.
fn check(goal: &LandGoal) -> Result<(), LandError> {
    let bad = |m: String| Err(LandError::Goal(m));
    if goal.heights.is_empty() && goal.distance.is_none() {
        return bad("no flight: expected at least one jump height".into());
    }
    if goal.distance.is_some() && goal.heights.len() > 1 {
        return bad(format!(
            "a forward jump lands once: expected at most one height, not {}",
            goal.heights.len()
        ));
    }
    for (k, h) in goal.heights.iter().enumerate() {
        if !(h.is_finite() && *h > 0.0) {
            return bad(format!("flight {} height {h} m: expected a positive length", k + 1));
        }
    }
    if let Some(d) = goal.distance.filter(|d| !(d.is_finite() && *d != 0.0)) {
        return bad(format!("distance {d} m: expected a non-zero length"));
    }
    if !(goal.rest_by.is_finite() && goal.rest_by > 0.0) {
        return bad(format!("rest by {} s: expected a positive time", goal.rest_by));
    }
    Ok(())
}

/// Search `job`'s robot (its scenario: start, feet, rest rule; not its valves, which the
/// design replaces) for a schedule meeting `goal`, one stage at a time:
///
/// - the push: for a jump in place every valve inflates from 0 and seals at the time, bisected
///   over [`PUSH_SEAL`], at which the push alone jumps the first height (out of reach, the nearer
///   bound); for a forward jump each muscle's window ([`FORWARD_WINDOW`]) by the swarm, on the
///   travel at touchdown, the torso's tilt there and the height if one is asked for;
/// - per flight a catch after its liftoff — vent, re-inflate, seal per group (the knees and the
///   others; for a forward jump every muscle) — by the swarm: the next flight's push, or, for
///   the last flight, the landing.
///
/// A catch whose best run makes no further flight ends the search there. If the best run comes
/// to rest, every valve still open then is sealed at the rest time and the schedule run once
/// more (the plan's run). `on_iteration` runs after each swarm iteration and returns false to
/// stop the search.
pub fn plan_landing(
    job: &PreparedJump,
    goal: &LandGoal,
    search: &LandSearch,
    mut on_iteration: impl FnMut(&LandProgress) -> bool,
) -> Result<LandPlan, LandError> {
    check(goal)?;
    let settings = PsoSettings {
        particles: search.particles,
        iterations: search.iterations,
        seed: search.seed,
        ..PsoSettings::default()
    };
    settings.validate()?;
    let forward = goal.distance.is_some();
    let actuators = &job.robot.actuation.actuators;
    let (group_of, groups): (Vec<usize>, usize) = if forward {
        ((0..actuators.len()).collect(), actuators.len())
    } else {
        (
            actuators
                .iter()
                .map(|a| usize::from(!in_knee_group(&a.joint)))
                .collect(),
            2,
        )
    };
    let runner = Runner {
        job,
        group_of,
        groups,
        limit: goal.rest_by + super::OVERRUN,
    };
    let standing = job.robot.standing_height;
    let mut sw = SimWorkspace::new(&job.robot);
    let catches = goal.flights();
    let stages = catches + usize::from(forward);
    let mut evaluations = 0;
    let mut stopped = false;
    let (mut design, mut events) = if forward {
        let window = [
            Bound::linear(FORWARD_WINDOW[0][0], FORWARD_WINDOW[0][1]),
            Bound::linear(FORWARD_WINDOW[1][0], FORWARD_WINDOW[1][1]),
        ];
        let bounds: Vec<Bound> = (0..runner.groups).flat_map(|_| window).collect();
        let windows = |x: &[f64]| -> GroupEvents {
            x.chunks(2)
                .map(|w| vec![(w[0], ValveAction::Inflate), (w[0] + w[1], ValveAction::Seal)])
                .collect()
        };
        let push_score = |r: &JumpResult| {
            let height = flight_score(goal, r, 0);
            match goal.travel_miss(r) {
                m if m.is_finite() && height < 10.0 => 10.0 * (m + height) + r.end_tilt.abs(),
                _ => 50.0 + 10.0 * height.min(10.0),
            }
        };
        // (A push scored on its slide too lands less often: 2 of seeds 1–7 instead of 6.)
        let push_done = |r: &JumpResult| {
            let done = goal.travel_miss(r) <= 0.25 * goal.distance_tolerance
                && flight_score(goal, r, 0) <= 0.5 * goal.height_tolerance
                && r.end_tilt.abs() <= TOUCHDOWN_TILT;
            if done { Verdict::Done } else { Verdict::Short }
        };
        let spec = StageSpec {
            stage: 1,
            kind: Stage::Push,
            design: &windows,
            end: EndCondition::Landing,
            objective: &push_score,
            verdict: &push_done,
        };
        let (x, runs, halt) = swarm_stage(&runner, &settings, &bounds, (&spec, stages), &mut on_iteration)?;
        evaluations += runs;
        stopped = halt;
        let events = windows(&x);
        (x, events)
    } else {
        let push = |seal: f64| -> GroupEvents {
            let e = vec![(0.0, ValveAction::Inflate), (seal, ValveAction::Seal)];
            vec![e; runner.groups]
        };
        let first = |r: Result<JumpResult, LandError>| r.ok().and_then(|r| r.flights.first().map(|f| f.apex_height));
        let (mut lo, mut hi) = (PUSH_SEAL[0], PUSH_SEAL[1]);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            evaluations += 1;
            if first(runner.run(&mut sw, &push(mid), EndCondition::Apex)).unwrap_or(0.0) < goal.heights[0] {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let seal = 0.5 * (lo + hi);
        (vec![seal], push(seal))
    };
    let mut result = runner.run(&mut sw, &events, EndCondition::Rest)?;
    evaluations += 1;
    let bounds = catch_group_bounds(runner.groups, CATCH_SEAL_MAX);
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
        let travel_reach = (0.5 * goal.distance_tolerance).max(goal.travel_miss(&result));
        let verdict = |r: &JumpResult| {
            if landing {
                match meets(goal, r, standing) && goal.miss(r) <= reach && goal.travel_miss(r) <= travel_reach {
                    true if r.largest_slide() < STILL_FEET => Verdict::Done,
                    true => Verdict::Met,
                    false => Verdict::Short,
                }
            } else if flight_score(goal, r, catch) <= 0.5 * goal.height_tolerance {
                Verdict::Done
            } else {
                Verdict::Short
            }
        };
        let base = events.clone();
        // Each group's catch is timed from the liftoff (one that would vent before the group's
        // last event is not a schedule, and scores +∞).
        let extend = |y: &[f64]| -> GroupEvents {
            base.iter()
                .zip(y.chunks(3))
                .map(|(e, c)| with_catch(e, liftoff, c))
                .collect()
        };
        let spec = StageSpec {
            stage: catch + usize::from(forward),
            kind: if landing { Stage::Landing } else { Stage::NextPush },
            design: &extend,
            end: EndCondition::Rest,
            objective: &objective,
            verdict: &verdict,
        };
        let (y, runs, halt) = swarm_stage(&runner, &settings, &bounds, (&spec, stages), &mut on_iteration)?;
        evaluations += runs;
        stopped = halt;
        design.extend(&y);
        events = extend(&y);
        result = runner.run(&mut sw, &events, EndCondition::Rest)?;
    }
    // At rest, every valve seals: the search's run ended there, so a valve still inflating or
    // venting after it would move the robot where no candidate was simulated.
    if result.end == EndReason::Rest {
        events = events.iter().map(|e| sealed_by(e, result.end_time)).collect();
        result = runner.run(&mut sw, &events, EndCondition::Rest)?;
        evaluations += 1;
    }
    let best = runner.job_with(&events, EndCondition::Rest)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use ValveAction::{Inflate, Seal, Vent};

    #[test]
    fn a_valve_open_at_rest_is_sealed_there_and_later_events_dropped() {
        let events = [(0.0, Inflate), (0.06, Seal), (0.3, Vent), (0.4, Inflate), (0.9, Seal)];
        assert_eq!(
            sealed_by(&events, 0.8),
            [(0.0, Inflate), (0.06, Seal), (0.3, Vent), (0.4, Inflate), (0.8, Seal)]
        );
        assert_eq!(
            sealed_by(&events, 0.35),
            [(0.0, Inflate), (0.06, Seal), (0.3, Vent), (0.35, Seal)]
        );
        // Sealed already: nothing to add; every event before the rest: unchanged.
        assert_eq!(sealed_by(&events, 0.2), [(0.0, Inflate), (0.06, Seal)]);
        assert_eq!(sealed_by(&events, 1.0), events);
    }
}
