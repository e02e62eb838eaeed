//! The model parameters system identification can fit (the three the thesis tuned by hand in
//! §5.2, plus the antagonistic springs and a valve delay), read from and written to a job.

use crate::pneumatics::{ValveEvent, ValveSchedule};
use crate::sim::{PreparedJump, prepare};

/// A parameter shared by every muscle-driven joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdParameter {
    /// Series tendon (muscle connection) stiffness, N/m (thesis §5.2, Eq. 6.12).
    TendonStiffness,
    /// Inner diameter of the valve-to-muscle tube, m: the flow restriction (thesis §4.2, Fig. 4.6).
    TubeDiameter,
    /// Viscous joint damping, N·m·s/rad (thesis §5.2).
    Damping,
    /// Scale of every antagonistic spring's stiffness (1 = the actuation file's), dimensionless.
    SpringScale,
    /// Delay added to every valve switch, s (valve and driver latency).
    ValveDelay,
}

impl IdParameter {
    /// Every parameter, in the order of [`IdParameter::parse`]'s names.
    pub const ALL: [IdParameter; 5] = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
        IdParameter::SpringScale,
        IdParameter::ValveDelay,
    ];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            IdParameter::TendonStiffness => "tendon_stiffness",
            IdParameter::TubeDiameter => "tube_diameter",
            IdParameter::Damping => "damping",
            IdParameter::SpringScale => "spring_stiffness",
            IdParameter::ValveDelay => "valve_delay",
        }
    }

    /// The SI unit of its value.
    pub fn unit(self) -> &'static str {
        match self {
            IdParameter::TendonStiffness => "N/m",
            IdParameter::TubeDiameter => "m",
            IdParameter::Damping => "N·m·s/rad",
            IdParameter::SpringScale => "× the file's",
            IdParameter::ValveDelay => "s",
        }
    }

    /// The parameter called `name` (see [`IdParameter::name`]).
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|p| p.name() == name.trim()).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|p| p.name()).collect();
            format!(
                "unknown parameter {:?}: expected one of {}",
                name.trim(),
                names.join(", ")
            )
        })
    }

    /// Its value in `job` (the first actuator's; identification sets all alike).
    pub fn get(self, job: &PreparedJump) -> f64 {
        let Some(a) = job.robot.actuation.actuators.first() else {
            return 0.0;
        };
        match self {
            IdParameter::TendonStiffness => a.tendon_stiffness,
            IdParameter::TubeDiameter => a.tube.diameter,
            IdParameter::Damping => a.loads.damping,
            IdParameter::SpringScale => 1.0,
            IdParameter::ValveDelay => 0.0,
        }
    }

    /// The default search interval around the starting value `x0`: a factor of four either
    /// way for the physical constants, ±20 ms for the delay.
    pub fn default_bounds(self, x0: f64) -> (f64, f64) {
        match self {
            IdParameter::ValveDelay => (x0 - 0.02, x0 + 0.02),
            _ => (x0 / 4.0, x0 * 4.0),
        }
    }

    /// A natural step of the parameter near `x0`, for scaling (its size when nonzero).
    pub fn scale(self, x0: f64) -> f64 {
        match self {
            IdParameter::ValveDelay => 1e-3,
            _ => x0.abs().max(1e-12),
        }
    }
}

/// Set `values` (one per parameter) on `job`, starting from `base` (so repeated calls do not
/// accumulate), and prepare it again: the initial state follows the parameters (a tube's dead
/// volume holds air at the start), exactly as a job loaded with these values would be.
pub fn apply(
    base: &PreparedJump,
    job: &mut PreparedJump,
    params: &[IdParameter],
    values: &[f64],
) -> Result<(), String> {
    let mut robot = base.robot.clone();
    let mut scenario = base.scenario.clone();
    for (&p, &x) in params.iter().zip(values) {
        if !x.is_finite() {
            return Err(format!("{} = {x}: not a finite number", p.name()));
        }
        if p == IdParameter::ValveDelay {
            for (joint, schedule) in &mut scenario.valves {
                let shifted: Vec<ValveEvent> = schedule
                    .events()
                    .iter()
                    .map(|e| ValveEvent {
                        time: (e.time + x).max(0.0),
                        action: e.action,
                    })
                    .collect();
                *schedule = ValveSchedule::new(shifted).map_err(|e| format!("valve_delay = {x} s, {joint}: {e}"))?;
            }
            continue;
        }
        let acts = &mut robot.actuation.actuators;
        for i in 0..acts.len() {
            // A joint's damping is its first muscle's; another muscle on the same joint (a
            // bi-articular one) keeps its own, so the fit does not count the joint twice.
            let first_on_joint = !acts[..i].iter().any(|b| b.joint == acts[i].joint);
            let a = &mut acts[i];
            match p {
                IdParameter::TendonStiffness => a.tendon_stiffness = x,
                IdParameter::TubeDiameter => {
                    // A dead volume that is the tube's (`dead_volume = "tube"`) follows it, as
                    // the actuation file with this diameter would load.
                    let follows = (a.muscle.dead_volume - a.tube.volume()).abs() <= 1e-12 * a.tube.volume();
                    a.tube.diameter = x;
                    if follows {
                        a.muscle.dead_volume = a.tube.volume();
                    }
                }
                IdParameter::Damping if first_on_joint => a.loads.damping = x,
                IdParameter::Damping => {}
                IdParameter::SpringScale => a.loads.spring_stiffness *= x,
                IdParameter::ValveDelay => {}
            }
        }
    }
    *job = prepare(&robot, &scenario).map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::sim::Scenario;

    fn job() -> PreparedJump {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
    }

    #[test]
    fn names_round_trip_and_an_unknown_name_lists_the_known_ones() {
        for p in IdParameter::ALL {
            assert_eq!(IdParameter::parse(p.name()), Ok(p));
        }
        let e = IdParameter::parse("stiffness").unwrap_err();
        assert!(e.contains("tendon_stiffness") && e.contains("valve_delay"), "{e}");
    }

    #[test]
    fn applying_sets_every_actuator_and_starts_from_the_base_each_time() {
        let base = job();
        let mut j = base.clone();
        let params = IdParameter::ALL;
        apply(&base, &mut j, &params, &[9_000.0, 0.004, 0.05, 2.0, 0.003]).unwrap();
        for (a, b) in j.robot.actuation.actuators.iter().zip(&base.robot.actuation.actuators) {
            assert_eq!(a.tendon_stiffness, 9_000.0);
            assert_eq!(a.tube.diameter, 0.004);
            assert!(
                (a.muscle.dead_volume - a.tube.volume()).abs() < 1e-18,
                "the tube's dead volume follows it"
            );
            assert!(a.muscle.dead_volume < b.muscle.dead_volume);
            assert_eq!(a.loads.damping, 0.05);
            assert_eq!(a.loads.spring_stiffness, 2.0 * b.loads.spring_stiffness);
            for (e, f) in a.valve.events().iter().zip(b.valve.events()) {
                assert!((e.time - (f.time + 0.003)).abs() < 1e-15);
            }
        }
        // The dead volume's air at the start follows the tube: the initial state changed.
        assert_ne!(j.y0, base.y0);
        apply(&base, &mut j, &params[3..4], &[1.0]).unwrap();
        assert_eq!(j.y0, base.y0);
        for (a, b) in j.robot.actuation.actuators.iter().zip(&base.robot.actuation.actuators) {
            assert_eq!(a.tendon_stiffness, b.tendon_stiffness, "back to the base");
            assert_eq!(a.valve.events(), b.valve.events());
        }
        assert!(apply(&base, &mut j, &params[..1], &[f64::NAN]).is_err());
    }
}
