//! A virtual test bench (no lab data ships with pamkit): documented virtual sensorized
//! muscles and a virtual 2-DOF arm run through the thesis' chapter-3 protocols, producing the
//! datasets the calibration and estimation code reads, plus jumping-robot muscle data.
//!
//! Truth: [`muscle`] (force law), [`sensor`] (optical sensor maps, with [`hysteresis`]),
//! [`pressure_loop`], [`equilibrium`] and [`rig`] (the arm). Measurement: [`noise`],
//! [`acquisition`]. Protocols: [`blocked_force`] (§3.1.4), [`characterization`] (§3.1.3),
//! [`arm_static`], [`arm_ellipse`] (§3.2.1), [`arm_force`] (§3.2.2), [`mesh`] (ch. 4).
//! Every number not in the thesis is marked "chosen" where it is defined.

pub mod acquisition;
pub mod arm_ellipse;
pub mod arm_force;
mod arm_log;
pub mod arm_static;
mod arm_trial;
pub mod blocked_force;
pub mod characterization;
pub mod commands;
pub mod equilibrium;
pub mod hysteresis;
pub mod mesh;
pub mod muscle;
pub mod noise;
pub mod pressure_loop;
pub mod rig;
pub mod sensor;

#[cfg(test)]
mod tests;

pub use arm_ellipse::EllipseSpeed;
pub use arm_force::ForceExperiment;
pub use arm_log::ARM_COLUMNS;
pub use noise::Noise;

use crate::calib::arm::Arm2Dof;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Sample rate of the arm logs and of the bench's control loop, Hz (thesis §3.1.2: 100 Hz).
pub const SAMPLE_HZ: f64 = 100.0;
/// Length of the window at the nominal pose that opens every arm trial, s (thesis §3.2 "Arm
/// initialization": contraction and angle baselines are averaged over it; force estimates
/// are baselined to the 7.5-N pre-tension).
pub const BASELINE_WINDOW_S: f64 = 5.0;

/// The arm the bench simulates: [`Arm2Dof::thesis`].
pub fn arm() -> Arm2Dof {
    Arm2Dof::thesis()
}

/// One table of synthetic data, written by the CLI as `file_stem.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// File name without extension, e.g. `muscle1_blocked_force`.
    pub file_stem: String,
    /// What the data are and how they were made.
    pub description: String,
    /// The columns, all of the same length.
    pub columns: Vec<Column>,
}

/// One column: `header` is `name_unit`, `values` are in that unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// e.g. `force_N`.
    pub header: String,
    /// Values in the header's unit.
    pub values: Vec<f64>,
}

impl Dataset {
    /// The column with this header, if any.
    pub fn column(&self, header: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.header == header)
            .map(|c| c.values.as_slice())
    }

    /// Number of rows (the first column's length; 0 without columns).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }
}

/// Round to `decimals` decimal places when `on` (a logger writing fixed decimals).
pub(crate) fn logged(values: Vec<f64>, decimals: i32, on: bool) -> Vec<f64> {
    if !on {
        return values;
    }
    let scale = 10f64.powi(decimals);
    values.into_iter().map(|v| (v * scale).round() / scale).collect()
}

/// Virtual bench: every dataset with the realistic noise of [`Noise::thesis`].
pub fn synthesize_all(seed: u64) -> Vec<Dataset> {
    synthesize_all_with(seed, &Noise::thesis())
}

/// Virtual bench: every dataset with the given noise. Deterministic in `seed`: each dataset
/// draws from its own ChaCha8 stream, so one dataset does not depend on another.
pub fn synthesize_all_with(seed: u64, noise: &Noise) -> Vec<Dataset> {
    let stream = |k: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(k);
        rng
    };
    let muscles = muscle::BenchMuscle::four();
    let sensors = sensor::SensorPair::four();
    let mut out = Vec::new();
    for k in 0..4 {
        out.push(blocked_force::blocked_force(
            k,
            &muscles[k],
            &sensors[k],
            noise,
            &mut stream(k as u64),
        ));
    }
    out.push(characterization::characterization(
        &muscles[0],
        &sensors[0],
        noise,
        &mut stream(10),
    ));
    out.push(arm_static::arm_static_points(noise, &mut stream(20)));
    for (i, speed) in EllipseSpeed::ALL.iter().enumerate() {
        out.push(arm_ellipse::arm_ellipse(*speed, noise, &mut stream(30 + i as u64)));
    }
    out.push(arm_force::arm_force(
        ForceExperiment::CommandedDisplacement,
        noise,
        &mut stream(40),
    ));
    out.push(arm_force::arm_force(
        ForceExperiment::FixedAntagonist,
        noise,
        &mut stream(41),
    ));
    out.push(mesh::mesh_blocked_force(noise, &mut stream(50)));
    out.push(mesh::mesh_volume(noise, &mut stream(51)));
    out
}
