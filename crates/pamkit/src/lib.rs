//! pamkit: modelling, simulation, planning and design of robots driven by pneumatic
//! artificial muscles, after the thesis "Sensing, design optimization, and motion
//! planning for agile pneumatic artificial muscle-driven robots".
//!
//! Layers, lowest first; a module imports only from modules before it (checked by
//! `tests/layers.rs`, described in `ARCHITECTURE.md`): [`keys`], [`plausibility`], [`units`]
//! (the file boundary); [`spatial`], [`linalg`]
//! (math); [`multibody`], [`pneumatics`], [`muscle`], [`transmission`] (physics);
//! [`actuation`] (muscle-driven joints); [`description`] (robot and scenario files);
//! [`robots`] (built-in robots); [`model`] (a whole robot); [`sim`] (hybrid simulation);
//! [`plan`] (ch. 5), [`design`] (ch. 6), [`calib`] (ch. 2–3), [`compare`] (measured against
//! simulated series, thesis Tables 5.2–5.3).

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// Dense kernels index several arrays with one counter; iterators would obscure the maths.
#![allow(clippy::needless_range_loop)]

pub mod actuation;
pub mod bisect;
pub mod calib;
pub mod compare;
pub mod description;
pub mod design;
pub mod golden;
pub mod identify;
pub mod keys;
pub mod linalg;
pub mod model;
pub mod multibody;
pub mod muscle;
pub mod plan;
pub mod plausibility;
pub mod pneumatics;
pub mod robots;
pub mod sim;
pub mod transmission;
pub mod units;

/// Screw theory on SE(3), the `pamkit-spatial` crate (below every physics module).
pub use pamkit_spatial as spatial;
