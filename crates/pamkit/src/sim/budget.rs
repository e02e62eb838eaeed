//! Run-size guard: before a run, bound its integration steps and output bytes from the
//! scenario alone, so a typo such as `step = "1e-9 s"` or `interval = "1e-6 s"` is refused in
//! a millisecond instead of running for minutes or filling the disk.

use super::outputs::trajectory_columns;
use super::prepare::PreparedJump;
use super::result::SimError;
use crate::description::scenario::IntegratorChoice;

/// Most integration steps a run may take without `--force`.
pub const MAX_STEPS: f64 = 1e7;
/// Most output bytes a run may write without `--force`.
pub const MAX_OUTPUT_BYTES: f64 = 1e9;
/// Output size above which a run is allowed but warned about, bytes.
pub const WARN_OUTPUT_BYTES: f64 = 1e8;
/// Steps above which a run is expected to take more than a couple of seconds (about 30 µs a
/// step on the reference machine): front ends show a progress bar.
pub const SLOW_STEPS: f64 = 5e4;
/// Bytes of one trajectory cell (a number in shortest round-trip form and a comma), measured
/// on the default jump's trajectory.csv (15.2 B).
const CELL_BYTES: f64 = 16.0;
/// Bytes of one sample in the animation and the plots.
const SAMPLE_BYTES: f64 = 300.0;

/// The size of a run, bounded before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSize {
    /// Integration steps: exact for fixed steps (to the time limit), a lower bound for adaptive
    /// ones (time limit / largest step).
    pub steps: f64,
    /// Trajectory rows, at most (to the time limit).
    pub rows: f64,
    /// Output bytes, at most.
    pub bytes: f64,
}

/// Bound the size of simulating `job` with recorded output.
pub fn estimate(job: &PreparedJump) -> RunSize {
    let sc = &job.scenario;
    let steps = match sc.integrator {
        IntegratorChoice::Rk4 { step } => sc.time_limit / step,
        IntegratorChoice::Dopri5 { max_step, .. } => sc.time_limit / max_step,
    };
    let rows = sc.time_limit / sc.output_interval + 1.0;
    let columns = trajectory_columns(&job.robot).len() as f64;
    RunSize {
        steps,
        rows,
        bytes: rows * (columns * CELL_BYTES + SAMPLE_BYTES),
    }
}

impl RunSize {
    /// Refuse a run over [`MAX_STEPS`] or [`MAX_OUTPUT_BYTES`] unless `force`; return the
    /// warnings for a large but allowed one. The error names the scenario key to change.
    pub fn check(&self, force: bool) -> Result<Vec<String>, SimError> {
        let mut warnings = Vec::new();
        if self.steps > MAX_STEPS {
            let msg = format!(
                "integrator: the run needs about {:.2e} steps (more than {MAX_STEPS:.0e}): raise integrator.step or \
                 lower end.time_limit",
                self.steps
            );
            if !force {
                return Err(SimError::TooLarge(format!("{msg}, or pass --force to run it anyway")));
            }
            warnings.push(msg);
        }
        if self.bytes > WARN_OUTPUT_BYTES {
            let msg = format!(
                "output.interval: up to {:.0} rows, about {:.0} MB of output: raise output.interval",
                self.rows,
                self.bytes * 1e-6
            );
            if self.bytes > MAX_OUTPUT_BYTES && !force {
                return Err(SimError::TooLarge(format!(
                    "{msg} (the limit is {:.0} MB), or pass --force to write it anyway",
                    MAX_OUTPUT_BYTES * 1e-6
                )));
            }
            warnings.push(msg);
        }
        Ok(warnings)
    }

    /// Whether the run is expected to take long enough to deserve a progress bar.
    pub fn is_slow(&self) -> bool {
        self.steps > SLOW_STEPS
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::sim::{Scenario, prepare};

    fn job(f: impl FnOnce(&mut Scenario)) -> PreparedJump {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut s = Scenario::default_jump(&joints);
        f(&mut s);
        prepare(&robot, &s).unwrap()
    }

    #[test]
    fn the_default_jump_is_small_and_typos_are_refused_unless_forced() {
        let size = estimate(&job(|_| {}));
        assert!(size.check(false).unwrap().is_empty());
        assert!(!size.is_slow());
        // 1 ms rows to the 1 s limit: 1001 rows of 85 columns.
        assert_eq!(size.rows, 1001.0);
        assert!(size.bytes > 1001.0 * 85.0 * 15.0 && size.bytes < 2e6, "{}", size.bytes);

        let tiny_step = estimate(&job(|s| s.integrator = IntegratorChoice::Rk4 { step: 1e-9 }));
        assert!((tiny_step.steps - 1e9).abs() < 1.0, "{}", tiny_step.steps);
        let e = tiny_step.check(false).unwrap_err().to_string();
        assert!(e.contains("integrator") && e.contains("--force"), "{e}");
        assert_eq!(tiny_step.check(true).unwrap().len(), 1);
        assert!(tiny_step.is_slow());

        let fine_output = estimate(&job(|s| s.output_interval = 1e-6));
        let e = fine_output.check(false).unwrap_err().to_string();
        assert!(e.contains("output.interval") && e.contains("MB"), "{e}");
        assert!(fine_output.check(true).unwrap()[0].contains("output.interval"));

        // 100 µs rows: 10,001 rows, about 16 MB: allowed, no warning; 20 µs: a warning.
        assert!(
            estimate(&job(|s| s.output_interval = 1e-4))
                .check(false)
                .unwrap()
                .is_empty()
        );
        let w = estimate(&job(|s| s.output_interval = 1e-5)).check(false).unwrap();
        assert!(w.len() == 1 && w[0].contains("MB"), "{w:?}");
    }
}
