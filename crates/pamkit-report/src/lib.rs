//! pamkit-report draws pamkit's figures, as a library: SVG line plots, SVG contour maps and the
//! self-contained HTML animation page of a recorded motion. It takes plain data (points, grids,
//! stick-figure frames) and returns the document as a `String`; it reads and writes no files and
//! knows no robotics file formats, so the `pamkit` CLI, Python bindings or any other front end can
//! use it alike.
//!
//! * [`LinePlot`]: several [`Series`] on linear or log axes, with a legend, vertical reference lines
//!   and annotated points ([`Marker`]).
//! * [`ContourPlot`]: a heat map of a grid `z[iy][ix]` with iso-lines (marching squares), a colour
//!   bar and grey cells where `z` is not finite ("infeasible").
//! * [`animation_html`]: an [`Animation`] as one HTML page that needs nothing else (stick figure,
//!   height trace, scrubber, play/pause).
//!
//! The SVG is written by hand with std only. Text is left to the viewer (`<text>` elements in
//! `font-family="sans-serif"`), so no fonts are needed when the figure is made; label widths are
//! estimated from typical sans-serif glyph widths to size the margins.
//!
//! # Example
//!
//! A line plot as an SVG string:
//!
//! ```
//! use pamkit_report::{LinePlot, LineStyle, Series};
//!
//! let t: Vec<f64> = (0..=50).map(|i| 0.01 * f64::from(i)).collect();
//! let p: Vec<f64> = t.iter().map(|t| 500.0 * (1.0 - (-t / 0.05).exp())).collect();
//! let svg = LinePlot::new("Pressure step response", "time t (s)", "pressure p (kPa)")
//!     .series(Series::from_xy("muscle", &t, &p))
//!     .series(Series::new("supply", vec![(0.0, 500.0), (0.5, 500.0)]).style(LineStyle::Dashed))
//!     .to_svg();
//! assert!(svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"));
//! assert!(svg.contains("Pressure step response"));
//! // write it with e.g. std::fs::write("step.svg", svg)
//! ```
//!
//! # Why not `plotters`
//!
//! The crate keeps its own SVG code instead of the `plotters` crate's SVG backend. Its tick rules
//! are exact and tested (1-2-5 steps that cover the data, decades with 2–9 minor ticks on log
//! axes, typographic minus signs), margins are sized from per-glyph width estimates without any
//! font files, and the output is deterministic: the same input gives the same bytes, which is how
//! changes to the figures are checked. All of it is a few thousand lines of std-only Rust, with
//! `serde_json` as the only dependency (for the animation's data).

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod animation;
mod axes;
#[cfg(any(test, feature = "browser-test"))]
pub mod browser_test;
mod contour;
#[cfg(test)]
mod examples;
mod series;
mod svg;
mod svg_plot;
mod ticks;
#[cfg(test)]
mod xml_check;

pub use animation::{Animation, AnimationFrame, animation_html};
pub use axes::{AxisMap, Scale};
pub use contour::{ContourPlot, iso_lines, iso_segments, viridis};
pub use series::{LineStyle, Marker, Series};
pub use svg_plot::{LegendPos, LinePlot};
pub use ticks::{log_ticks, nice_ticks};
