//! What to simulate: start pose, valve schedules, source pressure, integrator and the
//! end condition, in SI. The types sit below `sim` so the TOML reader ([`mod@file`]) needs
//! nothing from the simulator; `sim` re-exports them.

use crate::actuation::Switching;
use crate::pneumatics::ValveSchedule;

pub mod file;

pub use file::{
    DEFAULT_SCENARIO, FileRef, MANEUVERS, PlanRequest, ScenarioError, ScenarioFile, parse_scenario,
    parse_schedule_file, parse_valve_windows, resolve_valves, scenario_from_table, schedule_toml,
};

/// The start pose.
#[derive(Debug, Clone, PartialEq)]
pub enum StartPose {
    /// Symmetric crouch θ (rad): knee = 2θ, hip = −θ, torso level (jumping robot).
    Crouch(f64),
    /// Named joint angles (rad); unnamed joints 0, torso level, feet placed on the ground.
    Joints(Vec<(String, f64)>),
}

/// When the simulation stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndCondition {
    /// At the apex of the flight (the root's vertical velocity crosses zero).
    Apex,
    /// At the first touchdown after a flight.
    Landing,
    /// Only at the time limit.
    TimeLimit,
    /// Once the robot is at rest on its feet after landing (or after its last valve event, if
    /// it never leaves the ground), has fallen, or reaches the time limit.
    Rest,
}

impl EndCondition {
    /// Every end condition, in the order the docs list them.
    pub const ALL: [EndCondition; 4] = [
        EndCondition::Apex,
        EndCondition::Landing,
        EndCondition::Rest,
        EndCondition::TimeLimit,
    ];

    /// The end condition named `name` (as in scenario files), if any.
    pub fn parse(name: &str) -> Option<EndCondition> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            EndCondition::Apex => "apex",
            EndCondition::Landing => "landing",
            EndCondition::TimeLimit => "time",
            EndCondition::Rest => "rest",
        }
    }
}

/// How the feet meet the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// Coulomb friction with stick–slip, coefficient μ ≥ 0 (pamkit's default, μ = 0.9 as in
    /// the reference implementation): a foot sticks while |F_t| ≤ μ·F_n, else slides against
    /// `−μ·F_n` along its slip.
    Coulomb(f64),
    /// Feet pinned to the ground whatever the force until they lift off (the thesis' model,
    /// §5.1.3, Fig. 5.3); the report gives the friction coefficient the run would need.
    Pinned,
}

/// Friction coefficient of the reference implementation, used as the default (μ = 0.9).
pub const DEFAULT_FRICTION: f64 = 0.9;

/// Normal force, as a fraction of the robot's weight, below which a foot's friction demand
/// is not counted (near liftoff |F_t|/F_n grows without bound as F_n → 0).
pub const LOADED_FRACTION: f64 = 0.02;

impl Friction {
    /// The coefficient slip checks compare against: μ, or [`DEFAULT_FRICTION`] when pinned.
    pub fn check_coefficient(self) -> f64 {
        match self {
            Friction::Coulomb(mu) => mu,
            Friction::Pinned => DEFAULT_FRICTION,
        }
    }

    /// Name as written in scenario files and reports (`pinned`, or μ as a number).
    pub fn describe(self) -> String {
        match self {
            Friction::Coulomb(mu) => format!("Coulomb μ = {mu}"),
            Friction::Pinned => "pinned".into(),
        }
    }
}

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegratorChoice {
    /// Classical RK4 with a fixed step (s).
    Rk4 {
        /// Step, s.
        step: f64,
    },
    /// Dormand–Prince 5(4), adaptive, with relative tolerance and a largest step (s).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Largest step, s.
        max_step: f64,
    },
}

/// A jump to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Start pose (every muscle is attached taut and unpressurized there).
    pub start: StartPose,
    /// Valve schedule per driven joint name; joints not listed stay sealed.
    pub valves: Vec<(String, ValveSchedule)>,
    /// Source tank pressure (Pa absolute), overriding the actuation file.
    pub source_pressure: Option<f64>,
    /// Integrator.
    pub integrator: IntegratorChoice,
    /// End condition.
    pub end: EndCondition,
    /// Time limit, s.
    pub time_limit: f64,
    /// Ground contact model of the feet.
    pub friction: Friction,
    /// Valve switching: instantaneous (default), or the thesis' sigmoid blend (Eqs. 5.12–5.13)
    /// with the actuation's time constant, as the reference implementation's simulator uses.
    pub valve_switching: Switching,
    /// Output sample interval, s (trajectory rows).
    pub output_interval: f64,
    /// When a run to rest counts the robot at rest, and when any run counts it fallen.
    pub rest: RestRule,
}

/// When the robot is at rest or has fallen (`[end]` `rest_speed`, `rest_rate`, `rest_dwell`,
/// `fall_height`): the landing goals of issue 19, "at rest and upright", as bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestRule {
    /// Largest speed of the torso's translation at rest, m/s.
    pub speed: f64,
    /// Largest rate of the torso's rotation and of every joint at rest, rad/s.
    pub rate: f64,
    /// How long the robot must stay that still on stuck feet, s.
    pub dwell: f64,
    /// Torso height below which the robot has fallen, m; `None`: 10 % of the standing height,
    /// or half the start height for a start that low.
    pub fall_height: Option<f64>,
}

impl Default for RestRule {
    /// 0.02 m/s and 0.02 rad/s for 50 ms; the fall height by the standing height.
    fn default() -> Self {
        RestRule {
            speed: 0.02,
            rate: 0.02,
            dwell: 0.05,
            fall_height: None,
        }
    }
}

impl Scenario {
    /// The default jump: 60° crouch, every valve inflating at 0 s and sealing at 0.15 s,
    /// the actuation file's source pressure (65 psi for the built-in robot), to the apex.
    pub fn default_jump(joints: &[&str]) -> Scenario {
        let window = ValveSchedule::window(0.0, 0.15).unwrap_or_default();
        Scenario {
            start: StartPose::Crouch(60f64.to_radians()),
            valves: joints.iter().map(|j| (j.to_string(), window.clone())).collect(),
            source_pressure: None,
            integrator: IntegratorChoice::Dopri5 {
                rtol: 1e-5,
                max_step: 0.02,
            },
            end: EndCondition::Apex,
            time_limit: 1.0,
            friction: Friction::Coulomb(DEFAULT_FRICTION),
            valve_switching: Switching::Hard,
            output_interval: 1e-3,
            rest: RestRule::default(),
        }
    }
}
