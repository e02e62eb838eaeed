//! pamkit: modelling, simulation, planning and design of robots driven by pneumatic
//! artificial muscles, after the thesis "Sensing, design optimization, and motion
//! planning for agile pneumatic artificial muscle-driven robots".
//!
//! Layers (each imports only from those above it in this list): [`units`],
//! [`spatial`] and [`linalg`] (math); [`multibody`] (physics); [`description`]
//! (robot files); [`robots`] (built-in robots); [`plan`] (factor-graph planning, ch. 5).

// Dense kernels index several arrays with one counter; iterators would obscure the maths.
#![allow(clippy::needless_range_loop)]

pub mod actuation;
pub mod calib;
pub mod description;
pub mod design;
pub mod linalg;
pub mod model;
pub mod multibody;
pub mod muscle;
pub mod plan;
pub mod pneumatics;
pub mod robots;
pub mod sim;
pub mod spatial;
pub mod transmission;
pub mod units;
