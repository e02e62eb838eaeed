//! `plan.json` of a land plan: the goal, whether it is met, how the best run ended, its valve
//! events and the search.

use super::LandPlan;
use crate::sim::PreparedJump;
use serde_json::json;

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
        "goal": {"kind": match (g.distance, g.heights.len()) { (Some(_), _) => "forward", (None, 2) => "double-jump", _ => "land" },
                 "heights_m": g.heights, "height_tolerance_m": g.height_tolerance,
                 "distance_m": g.distance, "distance_tolerance_m": g.distance_tolerance,
                 "rest_by_s": g.rest_by, "upright_torso_m": g.upright * job.robot.standing_height},
        "met": plan.met,
        "jump_height_m": r.flights.first().map(|f| f.apex_height),
        "height_miss_m": Some(g.miss(r)).filter(|m| m.is_finite()),
        "travel_m": r.flights.first().and_then(|f| f.travel).map(|t| t[0]),
        "flights": flights,
        "end": r.end.name(), "end_s": r.end_time, "torso_height_m": r.end_root_height,
        "tilt_deg": r.end_tilt.to_degrees(),
        "landing": r.landing().map(|o| o.name()),
        "valves": valves,
        "search": {"method": if g.distance.is_some() {
                       "a particle swarm (thesis §6.2) over every muscle's push window on the travel and the torso's tilt at touchdown, then one over a vent, re-inflation and seal per muscle that lands it, each run simulated to rest on the scenario's feet"
                   } else {
                       "bisection of the push's seal time on the first flight's height, then per flight a particle swarm (thesis §6.2) over a vent, re-inflation and seal per joint group — the next flight's push, or the last flight's catch — each run simulated to rest on the scenario's feet"
                   },
                   "evaluations": plan.evaluations, "score": plan.score, "seconds": seconds},
    })
}
