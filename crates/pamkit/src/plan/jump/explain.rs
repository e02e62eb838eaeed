//! Why a plan stops short of its target: which factor families carry the remaining error of
//! the goal-constrained graph, and which bound on the valve times limits the jump.

use crate::plan::graph::KindSummary;
use crate::plan::jump::solve::JumpPlan;

/// A factor family: the groups a user reasons in, rather than the graph's factor kinds.
pub fn family(kind: &str) -> &'static str {
    match kind {
        k if k.starts_with("goal_") => "goal",
        "bounds" | "ordering" => "bounds",
        "friction_cone" => "friction cone",
        "prior_scalar" | "between_scalar" | "prior_pose" | "prior_vector" => "start and tie-break priors",
        "knot_time"
        | "scalar_trapezoid"
        | "vector_trapezoid"
        | "pose_trapezoid"
        | "valve_step_mass"
        | "scalar_hermite_simpson"
        | "vector_hermite_simpson"
        | "pose_hermite_simpson"
        | "valve_interval_mass"
        | "air_conservation" => "collocation",
        _ => "dynamics",
    }
}

/// Each family's share of the total error of a solve's `by_kind` report (fractions summing
/// to 1, largest first; families without error left out). Empty when there is no error.
pub fn error_shares(by_kind: &[KindSummary]) -> Vec<(&'static str, f64)> {
    let total: f64 = by_kind.iter().map(|k| k.error).sum();
    if !(total > 0.0 && total.is_finite()) {
        return Vec::new();
    }
    let mut shares: Vec<(&'static str, f64)> = Vec::new();
    for k in by_kind {
        let f = family(k.kind);
        match shares.iter_mut().find(|s| s.0 == f) {
            Some(s) => s.1 += k.error / total,
            None => shares.push((f, k.error / total)),
        }
    }
    shares.retain(|s| s.1 > 0.0);
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    shares
}

/// Shares as text, e.g. `goal 61 %, bounds 30 %, collocation 9 %` (families under 0.5 %
/// left out).
pub fn shares_text(shares: &[(&'static str, f64)]) -> String {
    let shown: Vec<String> = shares
        .iter()
        .filter(|s| s.1 >= 0.005)
        .map(|(f, s)| format!("{f} {:.0} %", s * 100.0))
        .collect();
    if shown.is_empty() {
        "none".to_string()
    } else {
        shown.join(", ")
    }
}

/// Why a plan stopped where it did, for its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// Share of the remaining error of the graph with the goal at the target, per family.
    pub shares: Vec<(&'static str, f64)>,
    /// The closest reachable height (m) and the valve-time bound that limits it, when the
    /// target is out of the bounds' reach.
    pub limiting_bound: Option<(f64, String)>,
}

/// The closest reachable height and the valve-time bound that limits it, from the jumps
/// simulated at the bounds: `upper` with every valve open from `open` (0 s, or a
/// countermovement's sink) to the planning horizon, `lower` with the shortest window (2 ms),
/// and `best`, the plan's own. The jump is not monotone in the close time (closing earlier
/// can jump higher), so the closest height is the better of the bound's and the plan's.
/// `None`: the target lies between them, so a miss is the solver's, not the bounds'.
pub fn limiting_bound(
    target: f64,
    (upper, lower, best): (f64, f64, f64),
    open: f64,
    horizon: f64,
) -> Option<(f64, String)> {
    if target > upper.max(best) {
        let (from, remedy) = if open > 0.0 {
            (
                format!("{:.0} ms", open * 1e3),
                "; the openings stop at the sink, past which the feet slide out",
            )
        } else {
            (
                "0 s".to_string(),
                ", or a countermovement (the valves opening once the robot has sunk)",
            )
        };
        Some((
            upper.max(best),
            format!(
                "the best plan found jumps {best:.3} m and every valve open from {from} to the planning horizon \
                 ({:.0} ms) {upper:.3} m: the close times stop at the horizon, the bound that limits the jump; a \
                 higher jump needs a later horizon, a higher source pressure or a deeper crouch{remedy}",
                horizon * 1e3
            ),
        ))
    } else if target < lower.min(best) {
        Some((
            lower.min(best),
            format!(
                "the shortest valve window (2 ms) jumps {lower:.3} m and the best plan {best:.3} m: the valve-time \
                 bounds allow no less; a lower jump needs a lower source pressure"
            ),
        ))
    } else {
        None
    }
}

/// The closest reachable travel (m, toward the target's side) when a forward jump's `target`
/// (m, positive) lies beyond both the warm-start family's `farthest` and the plan's own `best`,
/// with why; `None` otherwise (a miss is then the solver's).
pub fn limiting_travel(target: f64, farthest: f64, best: f64) -> Option<(f64, String)> {
    (target > farthest.max(best)).then(|| {
        (
            farthest.max(best),
            format!(
                "the best plan found travels {best:.3} m and the warm start's farthest (one side's valves opening up to \
                 half the horizon after the other's) {farthest:.3} m; a longer jump needs a later horizon, a higher \
                 source pressure or a deeper crouch"
            ),
        )
    })
}

/// Why a plan counts as missing its target (its simulated jump height, or a forward jump's
/// travel, more than `tolerance` m off), in the words `pamkit plan` prints: the closest
/// reachable value and its limiting bound, or the remaining error by factor family, or the
/// solver's termination; `None` on a hit.
pub fn miss_message(plan: &JumpPlan, tolerance: f64) -> Option<String> {
    let (target, simulated, what, option) = match plan.travel {
        Some(t) => (t.target, t.simulated.unwrap_or(f64::NAN), "travel", "--goal distance"),
        None => (plan.target_height, plan.simulated_height, "height", "--height"),
    };
    let several = !plan.settings.valve_slots.is_empty();
    // One window per valve: "0.0–67.0 ms, …"; several: each valve's windows in the summary's
    // order, "inflate 0.0–40.0 ms, vent …; inflate …".
    let windows_text = || {
        let per_valve: Vec<String> = plan
            .valve_windows()
            .iter()
            .map(|w| {
                w.iter()
                    .map(|(a, o, c)| {
                        let action = if several {
                            format!("{} ", a.name())
                        } else {
                            String::new()
                        };
                        format!("{action}{:.1}–{:.1} ms", o * 1e3, c * 1e3)
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .collect();
        per_valve.join(if several { "; " } else { ", " })
    };
    if (simulated - target).abs() <= tolerance {
        // A forward jump that travels its distance may still miss its height goal.
        return plan
            .settings
            .travel_height
            .filter(|h| plan.travel.is_some() && (plan.simulated_height - h).abs() > tolerance)
            .map(|h| {
                format!(
                    "no plan reaches a {h:.3} m jump with {target:.3} m of travel: the best plan found simulates to \
                     {:.3} m high and {simulated:.3} m of travel (valves open {}); remaining error by factor family: \
                     {}; try a lower height or a shorter distance",
                    plan.simulated_height,
                    windows_text(),
                    shares_text(&plan.explanation.shares)
                )
            });
    }
    let windows = windows_text();
    let shares = shares_text(&plan.explanation.shares);
    if let Some((closest, why)) = &plan.explanation.limiting_bound {
        return Some(format!(
            "no plan reaches {target:.3} m: the closest reachable {what} is {closest:.3} m ({why}); the best plan \
                 found simulates to {simulated:.3} m (valves open {windows}); remaining error by factor family: {shares}"
        ));
    }
    if plan.dynamics_satisfied {
        return Some(format!(
            "no plan reaches {target:.3} m: the closest the planner found simulates to {simulated:.3} m (valves open \
                 {windows}); remaining error by factor family: {shares}; try a smaller {option}"
        ));
    }
    Some(format!(
        "no plan reaches {target:.3} m: the solver did not converge ({}); the best found simulates to {simulated:.3} m. {}",
        plan.report.termination,
        plan.report.worst_kind().map_or(String::new(), |k| format!(
            "Largest remaining violation: {} (|r/σ| = {:.3e}).",
            k.kind, k.max_abs_whitened
        ))
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(kind: &'static str, error: f64) -> KindSummary {
        KindSummary {
            kind,
            factors: 1,
            error,
            max_abs_whitened: error.sqrt(),
            worst_factor: 0,
            worst_keys: Vec::new(),
        }
    }

    #[test]
    fn shares_add_up_by_family_and_read_as_the_issue_asks() {
        let by_kind = vec![
            kind("goal_torso_position", 61.0),
            kind("bounds", 20.0),
            kind("ordering", 10.0),
            kind("scalar_trapezoid", 5.0),
            kind("pose_trapezoid", 4.0),
            kind("joint_pose", 0.0),
        ];
        let s = error_shares(&by_kind);
        assert_eq!(
            s.iter().map(|x| x.0).collect::<Vec<_>>(),
            ["goal", "bounds", "collocation"]
        );
        assert!((s.iter().map(|x| x.1).sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(shares_text(&s), "goal 61 %, bounds 30 %, collocation 9 %");
        assert!(error_shares(&[kind("bounds", 0.0)]).is_empty());
        assert_eq!(family("link_wrench"), "dynamics");
        assert_eq!(family("goal_vertical_velocity"), "goal");
        assert_eq!(family("goal_torso_twist"), "goal");
        for k in ["pose_hermite_simpson", "valve_interval_mass", "scalar_hermite_simpson"] {
            assert_eq!(family(k), "collocation", "{k}");
        }
    }

    #[test]
    fn the_limiting_bound_is_the_side_the_target_falls_out_of() {
        let (h, why) = limiting_bound(0.3, (0.244, 0.01, 0.2), 0.0, 0.4).unwrap();
        assert_eq!(h, 0.244);
        assert!(
            why.starts_with("the best plan found jumps 0.200 m and every valve open from 0 s to the planning horizon (400 ms) 0.244 m"),
            "{why}"
        );
        // A plan that beats the bound's jump is the closest.
        assert_eq!(limiting_bound(0.3, (0.244, 0.01, 0.246), 0.0, 0.4).unwrap().0, 0.246);
        let (h, why) = limiting_bound(0.005, (0.244, 0.01, 0.02), 0.0, 0.4).unwrap();
        assert_eq!(h, 0.01);
        assert!(why.contains("shortest valve window"), "{why}");
        assert!(limiting_bound(0.2, (0.244, 0.01, 0.19), 0.0, 0.4).is_none());
        // A squat jump's limit suggests the countermovement; a countermovement's names its sink.
        assert!(
            limiting_bound(0.3, (0.244, 0.01, 0.2), 0.0, 0.4)
                .unwrap()
                .1
                .contains("countermovement")
        );
        let (_, why) = limiting_bound(0.5, (0.38, 0.01, 0.37), 0.124, 0.4).unwrap();
        assert!(
            why.contains("open from 124 ms") && !why.contains("countermovement"),
            "{why}"
        );
    }
}
