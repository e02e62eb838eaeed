//! The jump planner (thesis §5.1–5.2): a target jump height in, valve open/close times out.
//!
//! The trajectory is transcribed by hybrid multi-phase direct collocation (§5.1.2): one phase
//! per contact mode of a simulated jump — both feet held, then flight — each with its duration
//! as a decision variable and its knots joined by Hermite–Simpson collocation (or the thesis'
//! trapezoid, Eq. 5.5) on a mesh refined to the jump ([`mesh`]). Every knot carries the
//! rigid-body sub-graph of Fig. 5.3 ([`crate::plan::factors::rigid`]) and, per muscle, the
//! joint-torque sub-graph of Fig. 5.4 ([`crate::plan::factors`]), sharing the source-tank
//! nodes; the valve window of Eq. 5.13 is integrated over each step or interval. Priors fix
//! the start state; the goal (§5.2) puts the last knot's torso at the standing height plus the
//! target with its whole twist zero — the apex, without spin or drift — and, optionally, the
//! stance inequalities hold at every held knot. A forward jump ([`forward`]) runs on through
//! the flight instead: its last knot is the first touchdown (a foot on the ground, §5.1.2's
//! guard) with the torso the target distance along x from its start. Eight valve times (t_o, t_c per muscle) are
//! bounded (0 ≤ t_o < t_c ≤ horizon); weak, reported priors pull each opening toward 0 s (or a
//! countermovement's sink time, [`maneuver`]) and the valve groups' close times together, the
//! tie-breaks for the freedom the goal leaves.
//!
//! [`solve::plan_jump`] solves the goal-constrained graph by a feasible-path SQP: Gauss–Newton
//! steps of the whole graph move the valve times, projections with the valve times held keep
//! every iterate on the discretized dynamics, and one hard-valve simulation checks the result.

pub mod assemble;
pub mod explain;
pub mod forward;
pub mod goal;
pub mod initial;
pub mod maneuver;
pub mod mesh;
pub mod outputs;
pub mod solve;
pub mod valve_windows;

#[cfg(test)]
mod acceptance_tests;

use crate::multibody::DynamicsError;
use crate::plan::factors::rigid::RigidError;
use crate::plan::graph::GraphError;
use crate::pneumatics::ValveError;
use crate::sim::SimError;

/// Why a plan could not be made. Variants wrapping another error keep it as their
/// [`std::error::Error::source`], so a front end can print the whole chain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A setting is out of range.
    #[error("{name} = {value} {unit}: expected {expected}")]
    Setting {
        /// Setting name.
        name: &'static str,
        /// The rejected value, SI.
        value: f64,
        /// Its SI unit.
        unit: &'static str,
        /// What was expected.
        expected: &'static str,
    },
    /// The initial jump cannot seed the graph (it never inflates, falls over, never lifts off…).
    #[error("initialization: {0}")]
    Initialization(String),
    /// A simulation the planner runs (the initial guess or a verification) failed.
    #[error("the {stage} simulation failed")]
    Simulation {
        /// "initial", "verification", "countermovement sink", "scenario-feet check" or
        /// "landing check".
        stage: &'static str,
        /// What failed.
        #[source]
        source: SimError,
    },
    /// The robot's dynamics could not be evaluated while sampling the initial knots.
    #[error("initialization: the dynamics at {time_ms:.1} ms")]
    InitialDynamics {
        /// Time of the knot, ms.
        time_ms: f64,
        /// What failed.
        #[source]
        source: DynamicsError,
    },
    /// A rigid-body factor or knot could not be built.
    #[error("building the trajectory graph's rigid-body factors")]
    Rigid(#[source] RigidError),
    /// The factor graph rejected a factor or a variable, or its solver failed.
    #[error("{stage} the trajectory graph")]
    Graph {
        /// "building" or "solving".
        stage: &'static str,
        /// What failed.
        #[source]
        source: GraphError,
    },
    /// The goal does not fit the maneuver (a forward jump without a distance, a squat jump
    /// with one).
    #[error("maneuver {maneuver}: {reason}")]
    Maneuver {
        /// The maneuver's name.
        maneuver: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The graph has no knots (no phases to plan over).
    #[error("the trajectory graph has no knots")]
    NoKnots,
    /// A planned valve window is not a valid schedule.
    #[error("joint {joint}: the planned valve window")]
    ValveWindow {
        /// The actuated joint.
        joint: String,
        /// Why the window was rejected.
        #[source]
        source: ValveError,
    },
}

impl PlanError {
    /// A graph error while building.
    pub fn building(source: GraphError) -> Self {
        PlanError::Graph {
            stage: "building",
            source,
        }
    }

    /// A graph error while solving.
    pub fn solving(source: GraphError) -> Self {
        PlanError::Graph {
            stage: "solving",
            source,
        }
    }
}

impl From<RigidError> for PlanError {
    fn from(e: RigidError) -> Self {
        PlanError::Rigid(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::plan::jump::assemble::PlanSettings;
    use crate::plan::jump::solve::{plan_jump, planner_lm};
    use crate::sim::{Scenario, prepare};
    use std::error::Error as _;

    #[test]
    fn a_bad_target_is_a_setting_error_and_wrapped_errors_keep_their_source() {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let job = prepare(&robot, &Scenario::default_jump(&joints)).unwrap();
        for bad in [-0.1, 0.0, f64::NAN] {
            let settings = PlanSettings {
                target_height: bad,
                ..PlanSettings::default()
            };
            let Err(e) = plan_jump(&job, &settings, planner_lm(1)) else {
                panic!("target {bad} m was accepted");
            };
            assert!(
                matches!(
                    e,
                    PlanError::Setting {
                        name: "target height",
                        unit: "m",
                        ..
                    }
                ),
                "{e:?}"
            );
            assert!(e.to_string().contains("target height"), "{e}");
        }
        for bad in [0.0, f64::NAN, f64::INFINITY] {
            let settings = PlanSettings {
                travel: Some(bad),
                ..PlanSettings::default()
            };
            let Err(e) = plan_jump(&job, &settings, planner_lm(1)) else {
                panic!("travel {bad} m was accepted");
            };
            assert!(matches!(e, PlanError::Setting { name: "travel", .. }), "{e:?}");
        }
        let inner = GraphError::DimensionMismatch {
            what: "noise model".into(),
            expected: 6,
            found: 3,
        };
        let e = PlanError::solving(inner.clone());
        assert_eq!(e.to_string(), "solving the trajectory graph");
        let source = e.source().expect("the graph error is the source");
        assert_eq!(source.to_string(), inner.to_string());
    }
}
