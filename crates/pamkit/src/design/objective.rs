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
    /// Largest allowed slide of any foot over the run ([`crate::sim::FootReport::slip_distance`]), m
    /// (none when `None`; only Coulomb feet slide).
    pub max_slide: Option<f64>,
}

impl Constraints {
    /// Whether the jump, run with the contact model `friction`, respects every limit.
    pub fn satisfied(&self, r: &JumpResult, friction: Friction) -> bool {
        if let Some(p) = self.max_pressure_gauge
            && r.peaks.iter().any(|m| m.pressure_gauge > p)
        {
            return false;
        }
        if let Some(d) = self.max_slide
            && r.feet.iter().any(|f| f.slip_distance > d)
        {
            return false;
        }
        !self.no_slip || !r.slipped(friction.check_coefficient())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::FootReport;

    #[test]
    fn a_slide_limit_rejects_only_the_feet_that_slide_farther() {
        let mut r = JumpResult::empty();
        let foot = |d: f64| FootReport {
            slip_distance: d,
            ..FootReport::default()
        };
        r.feet = vec![foot(0.001), foot(0.0029)];
        let limit = Constraints {
            max_slide: Some(0.003),
            ..Constraints::default()
        };
        let coulomb = Friction::Coulomb(0.9);
        assert!(limit.satisfied(&r, coulomb));
        r.feet[0] = foot(0.0031);
        assert!(!limit.satisfied(&r, coulomb));
        assert!(Constraints::default().satisfied(&r, coulomb));
    }
}
