//! Calibration and estimation (thesis ch. 2–3): polynomial fits of muscle and sensor models
//! to bench data, sensor-based estimation of muscle length and force and of a 2-DOF arm's
//! joint angles, torques and end-effector forces, offline filters and error statistics.

pub mod arm;
pub mod arm_file;
pub mod bench;
pub mod blocked_force;
pub mod calibration;
pub mod estimate;
pub mod export;
pub mod filter;
pub mod fit;
pub mod lsq;
pub mod polynomial;
pub mod quality;
pub mod setpoint;
pub mod stats;
pub mod table;
