//! pamkit: modelling, simulation, planning and design of robots driven by pneumatic
//! artificial muscles, after the thesis "Sensing, design optimization, and motion
//! planning for agile pneumatic artificial muscle-driven robots".
//!
//! Layers (each imports only from those above it in this list): [`units`],
//! [`spatial`] and [`linalg`] (math); [`multibody`] (physics); [`description`]
//! (robot files); [`robots`] (built-in robots).

pub mod linalg;
pub mod multibody;
pub mod spatial;
pub mod units;
