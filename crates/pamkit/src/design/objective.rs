//! What a design study maximises, and the penalty for designs that cannot jump.

use crate::sim::{EndReason, Friction, JumpResult};

/// Cost given to a design that cannot be simulated (an impossible cam, a failed solve):
/// worse than any real design, never NaN. Costs are minimised (a jump height h costs −h m).
pub const INFEASIBLE_COST: f64 = 1e3;

/// The quantity a study optimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// Jump height (highest torso height minus the standing height), maximised (default).
    JumpHeight,
    /// Rise of the centre of mass, maximised.
    ComRise,
    /// Time of the first liftoff, minimised (earlier is better).
    LiftoffTime,
    /// Peak centre-of-mass power, maximised.
    PeakPower,
    /// Air taken from the tank, minimised.
    AirUsed,
}

impl Objective {
    /// Name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Objective::JumpHeight => "jump_height_m",
            Objective::ComRise => "com_rise_m",
            Objective::LiftoffTime => "liftoff_time_s",
            Objective::PeakPower => "peak_com_power_W",
            Objective::AirUsed => "air_used_kg",
        }
    }

    /// The objective's value for a finished jump (in SI units).
    pub fn value(self, r: &JumpResult) -> f64 {
        match self {
            Objective::JumpHeight => r.jump_height,
            Objective::ComRise => r.com_rise,
            Objective::LiftoffTime => r.liftoff_time().unwrap_or(f64::INFINITY),
            Objective::AirUsed => r.air_used,
            Objective::PeakPower => r.peak_com_power,
        }
    }

    /// The cost to minimise; designs that never lift off (or fall) get the infeasible cost.
    /// `friction` is the scenario's contact model (for the `no_slip` constraint).
    pub fn cost(self, r: &JumpResult, constraints: &Constraints, friction: Friction) -> f64 {
        let lifted = r.liftoff_time().is_some();
        if r.end == EndReason::Fell || !lifted || !constraints.satisfied(r, friction) {
            return INFEASIBLE_COST;
        }
        let v = self.value(r);
        let c = match self {
            Objective::JumpHeight | Objective::ComRise | Objective::PeakPower => -v,
            Objective::LiftoffTime | Objective::AirUsed => v,
        };
        if c.is_finite() { c } else { INFEASIBLE_COST }
    }
}

/// Limits a design must respect.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Constraints {
    /// Largest allowed muscle gauge pressure, Pa (none when `None`).
    pub max_pressure_gauge: Option<f64>,
    /// Reject designs whose feet slip by [`crate::sim::FootReport::slips`]: they slide while
    /// loaded (Coulomb), or need more friction than μ (pinned: the reference's 0.9).
    pub no_slip: bool,
}

impl Constraints {
    /// Whether the jump, run with the contact model `friction`, respects every limit.
    pub fn satisfied(&self, r: &JumpResult, friction: Friction) -> bool {
        if let Some(p) = self.max_pressure_gauge
            && r.peaks.iter().any(|m| m.pressure_gauge > p)
        {
            return false;
        }
        !self.no_slip || !r.slipped(friction.check_coefficient())
    }
}
