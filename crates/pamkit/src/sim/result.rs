//! What a simulated jump produces: events, metrics, per-foot friction and slip, samples.

use super::contact_state::{FootMode, mask_of};
use crate::multibody::DynamicsError;

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The dynamics could not be solved at some instant. The message carries the cause, so it
    /// is not also the error's `source` (a front end printing the chain would repeat it).
    #[error("dynamics failed at t = {time:.6} s: {cause}")]
    Dynamics {
        /// Time of the failure, s.
        time: f64,
        /// What failed.
        cause: DynamicsError,
    },
    /// The scenario does not fit the robot.
    #[error("{0}")]
    Scenario(String),
    /// The integrator took [`MAX_STEPS`] steps without finishing (steps collapsed, e.g. at a
    /// chattering contact): the run is abandoned rather than left to run for hours.
    #[error(
        "the integration stalled at t = {time:.6} s after {steps} steps (last step {step:.3e} s, \
         {events} contact events): the dynamics are too stiff or chatter at that instant"
    )]
    Stalled {
        /// Time reached, s.
        time: f64,
        /// Steps taken, accepted and rejected.
        steps: usize,
        /// The last step size, s.
        step: f64,
        /// Contact events so far.
        events: usize,
    },
    /// A state entry became NaN or infinite: the step is too coarse or the model blew up.
    #[error("{quantity} became non-finite at t = {time:.6} s: the integration blew up; try {suggestion}")]
    NonFinite {
        /// What became non-finite, e.g. "joint knee_l velocity".
        quantity: String,
        /// Time of the step it first appeared in, s.
        time: f64,
        /// A finer integrator setting.
        suggestion: String,
    },
    /// A health check of the finished run failed (contact drift, air mass): its numbers
    /// cannot be trusted.
    #[error("the integration is too coarse: {check}; try {suggestion}")]
    Inaccurate {
        /// Which check failed, with its numbers.
        check: String,
        /// A finer integrator setting.
        suggestion: String,
    },
    /// The run would be larger than the guard allows (see [`crate::sim::budget`]).
    #[error("{0}")]
    TooLarge(String),
}

/// Most integrator steps (accepted and rejected) a run may take: a default jump takes about
/// 40 and stiff design-study runs (the raw x0 force model) about 10,000.
pub const MAX_STEPS: usize = 50_000;

/// Why the simulation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    /// Apex of the flight reached.
    Apex,
    /// A foot touched down after a flight.
    Landing,
    /// The time limit.
    TimeLimit,
    /// The root fell below 10 % of its standing height (or half its start height), or, in a
    /// run to rest, a link frame (a knee, a hip) reached the ground.
    Fell,
    /// At rest on its feet after a landing (`[end] condition = "rest"`).
    Rest,
}

impl EndReason {
    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Apex => "apex",
            EndReason::Landing => "landing",
            EndReason::TimeLimit => "time_limit",
            EndReason::Fell => "fell",
            EndReason::Rest => "rest",
        }
    }
}

/// What happened at a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactEventKind {
    /// The normal force reached zero: the foot left the ground.
    Liftoff,
    /// The foot's height reached zero: it landed (perfectly plastic impact).
    Touchdown,
    /// A stuck foot's tangential force reached μ·F_n: it started sliding.
    SlipStart,
    /// A sliding foot's slip velocity reached zero with its stick force inside the cone.
    Stick,
}

impl ContactEventKind {
    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            ContactEventKind::Liftoff => "liftoff",
            ContactEventKind::Touchdown => "touchdown",
            ContactEventKind::SlipStart => "slip",
            ContactEventKind::Stick => "stick",
        }
    }
}

/// A contact event found during the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Time, s.
    pub time: f64,
    /// Index of the contact in the robot model (`model.contacts[i].name`, e.g. `foot_r`).
    pub contact: usize,
    /// What happened.
    pub kind: ContactEventKind,
}

/// A touchdown's perfectly plastic impact (thesis §5.1.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// Time, s.
    pub time: f64,
    /// The contact that touched down (model order).
    pub contact: usize,
    /// Normal impulse of the ground on that foot, N·s.
    pub normal_impulse: f64,
    /// Magnitude of its tangential impulse, N·s.
    pub tangential_impulse: f64,
    /// Kinetic energy the impact took, J (never negative for a plastic impact).
    pub energy_lost: f64,
    /// Whether the foot landed sliding (its sticking impulse left the friction cone).
    pub sliding: bool,
    /// Whether the robot had been in flight (every foot off the ground) before it.
    pub after_flight: bool,
}

/// How a run that landed ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LandingOutcome {
    /// At rest on its feet.
    Landed,
    /// The torso came down or a link frame reached the ground.
    Fallen,
    /// Still moving at the end of the run.
    Moving,
}

impl LandingOutcome {
    /// Name for reports.
    pub fn name(self) -> &'static str {
        match self {
            LandingOutcome::Landed => "landed",
            LandingOutcome::Fallen => "fallen",
            LandingOutcome::Moving => "still moving",
        }
    }
}

/// One foot's friction and slip over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootReport {
    /// Largest |F_t|/F_n while stuck with the normal force above
    /// [`super::LOADED_FRACTION`] of the robot's weight: the friction coefficient the run
    /// needs (0 if the foot never carried that much), at the end of each accepted step.
    pub friction_demand: f64,
    /// When that demand occurred, s.
    pub friction_demand_time: f64,
    /// Distance slid along the ground, m.
    pub slip_distance: f64,
    /// Time spent sliding, s.
    pub slip_time: f64,
    /// Time spent sliding with the normal force above [`super::LOADED_FRACTION`] of the weight, s.
    pub loaded_slip_time: f64,
}

impl FootReport {
    /// Whether the foot slips by pamkit's one rule (used by reports, the design studies'
    /// `no_slip` constraint and the planner): it slid while loaded, or, while stuck and
    /// loaded, needed more friction than `mu`.
    pub fn slips(&self, mu: f64) -> bool {
        self.loaded_slip_time > 0.0 || self.friction_demand > mu
    }
}

/// Work done by the integrator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected (too inaccurate) steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Smallest accepted step, s.
    pub min_step: f64,
    /// Largest accepted step, s.
    pub max_step: f64,
    /// Steps spent locating events.
    pub event_iterations: usize,
}

impl IntegratorStats {
    /// The counts of a run about to start: nothing done, no step taken yet (the smallest step
    /// so far infinite).
    pub fn starting() -> Self {
        Self {
            min_step: f64::INFINITY,
            ..Default::default()
        }
    }
}

/// Per-muscle extremes over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MusclePeaks {
    /// Peak gauge pressure, Pa.
    pub pressure_gauge: f64,
    /// Peak muscle force, N.
    pub force: f64,
    /// Peak |joint torque|, N·m.
    pub torque: f64,
    /// Peak contraction, m.
    pub contraction: f64,
}

/// One flight of a run: from the instant no foot is on the ground to the next touchdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// When the last foot left the ground, s.
    pub liftoff: f64,
    /// When the root was highest in the flight, s.
    pub apex_time: f64,
    /// The root's highest point in the flight minus the standing height, m (the flight's jump
    /// height, thesis ch. 5).
    pub apex_height: f64,
    /// When a foot touched down again, s (`None` if the run ended in the air).
    pub touchdown: Option<f64>,
    /// The root's horizontal travel from its start to the touchdown, m (world x, y).
    pub travel: Option<[f64; 2]>,
}

/// Everything a jump produced.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpResult {
    /// Why it stopped.
    pub end: EndReason,
    /// Final time, s.
    pub end_time: f64,
    /// Contact events (liftoff, touchdown, slip, stick) in time order.
    pub events: Vec<ContactEvent>,
    /// Time of the apex, if reached, s.
    pub apex_time: Option<f64>,
    /// Highest root height reached, m.
    pub max_root_height: f64,
    /// Jump height: apex root height minus the standing height (thesis ch. 5), m.
    pub jump_height: f64,
    /// Rise of the centre of mass from the start to its highest point, m.
    pub com_rise: f64,
    /// Largest centre-of-mass power m·a·v over the accepted steps, W (thesis Figs. 6.9, 6.13).
    pub peak_com_power: f64,
    /// Per-muscle peaks (actuator order).
    pub peaks: Vec<MusclePeaks>,
    /// Air taken from the tank, kg.
    pub air_used: f64,
    /// Air mass of tank + muscles + vented at the start and the end, kg.
    pub air_mass: (f64, f64),
    /// Per contact (model order): friction demand and slip.
    pub feet: Vec<FootReport>,
    /// Integrator work.
    pub stats: IntegratorStats,
    /// Largest distance a stuck contact drifted from where it was pinned, m (the contact
    /// constraints are imposed on accelerations, so this measures integration drift).
    pub max_contact_drift: f64,
    /// Every touchdown impact, in time order.
    pub impacts: Vec<Impact>,
    /// Every flight, in time order (a double jump has two).
    pub flights: Vec<Flight>,
    /// Largest normal force on any foot after the first touchdown that followed a flight, N.
    pub peak_landing_force: f64,
    /// Angle of the root's z axis from the world's vertical at the end, rad.
    pub end_tilt: f64,
    /// Root height at the end, m.
    pub end_root_height: f64,
    /// Recorded samples (empty unless recording).
    pub samples: Vec<Sample>,
}

impl JumpResult {
    /// A result with nothing in it, to be filled by [`super::simulate_into`].
    pub fn empty() -> Self {
        Self {
            end: EndReason::TimeLimit,
            end_time: 0.0,
            events: Vec::new(),
            apex_time: None,
            max_root_height: 0.0,
            jump_height: 0.0,
            com_rise: 0.0,
            peak_com_power: 0.0,
            peaks: Vec::new(),
            air_used: 0.0,
            air_mass: (0.0, 0.0),
            feet: Vec::new(),
            stats: IntegratorStats::default(),
            max_contact_drift: 0.0,
            impacts: Vec::new(),
            flights: Vec::new(),
            peak_landing_force: 0.0,
            end_tilt: 0.0,
            end_root_height: 0.0,
            samples: Vec::new(),
        }
    }

    /// How the run ended after landing: `None` if no foot touched down after a flight.
    pub fn landing(&self) -> Option<LandingOutcome> {
        self.impacts.iter().find(|i| i.after_flight)?;
        Some(match self.end {
            EndReason::Rest => LandingOutcome::Landed,
            EndReason::Fell => LandingOutcome::Fallen,
            _ => LandingOutcome::Moving,
        })
    }

    /// Time of the first liftoff, s.
    pub fn liftoff_time(&self) -> Option<f64> {
        self.events
            .iter()
            .find(|e| e.kind == ContactEventKind::Liftoff)
            .map(|e| e.time)
    }

    /// Whether any foot slips by [`FootReport::slips`] against `mu`.
    pub fn slipped(&self, mu: f64) -> bool {
        self.feet.iter().any(|f| f.slips(mu))
    }

    /// The farthest any foot slid, m (0 for feet that held or were pinned).
    pub fn largest_slide(&self) -> f64 {
        self.feet.iter().map(|f| f.slip_distance).fold(0.0, f64::max)
    }

    /// Largest friction demand of any foot (the μ the run needs while stuck and loaded).
    pub fn friction_demand(&self) -> f64 {
        self.feet.iter().map(|f| f.friction_demand).fold(0.0, f64::max)
    }
}

/// A recorded instant: time, each contact's mode, state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Mode of each contact (model order) over the step the sample lies in.
    pub modes: Vec<FootMode>,
    /// The state vector ([`crate::model::StateLayout`]).
    pub y: Vec<f64>,
}

impl Sample {
    /// Bit mask of the contacts on the ground (bit c for contact c).
    pub fn held(&self) -> u32 {
        mask_of(&self.modes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dynamics_failure_names_its_cause_once_whether_or_not_the_chain_is_printed() {
        let e = SimError::Dynamics {
            time: 0.4626,
            cause: DynamicsError::NotFinite("state or torque"),
        };
        let text = e.to_string();
        assert_eq!(
            text,
            "dynamics failed at t = 0.462600 s: state or torque contains a non-finite value"
        );
        // Not also the source: a front end printing the chain (anyhow's `{:#}`) shows it once.
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(anyhow_like(&e).matches("non-finite").count(), 1);
    }

    /// The error and its sources joined by ": ", as a chain-printing front end shows them.
    fn anyhow_like(e: &dyn std::error::Error) -> String {
        let mut parts = vec![e.to_string()];
        let mut s = e.source();
        while let Some(x) = s {
            parts.push(x.to_string());
            s = x.source();
        }
        parts.join(": ")
    }
}
