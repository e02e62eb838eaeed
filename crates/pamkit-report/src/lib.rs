//! pamkit-report draws pamkit's figures, as a library: SVG line plots, SVG contour maps and the
//! self-contained HTML animation page of a recorded motion. It takes plain data (points, grids,
//! stick-figure frames) and returns the document as a `String` (writing it is the caller's job);
//! it knows no robotics file formats, so the `pamkit` CLI, Python bindings or any other front end
//! can use it alike.
//!
//! * [`LinePlot`]: several [`Series`] on linear or log axes, with a legend, vertical reference lines
//!   and annotated points ([`Marker`]).
//! * [`ContourPlot`]: a heat map of a grid `z[iy][ix]` with iso-lines (marching squares), a colour
//!   bar and grey cells where `z` is not finite ("infeasible").
//! * [`animation_html`]: an [`Animation`] as one HTML page that needs nothing else (stick figure,
//!   height trace, scrubber, play/pause). Its skeleton, style sheet and scripts are the files in
//!   `assets/`, compiled in with `include_str!` and inlined into the page.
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
//! # Why its own SVG code, not `plotters`
//!
//! The `plotters` crate (SVG backend, default features off) could draw the line plots, but the
//! figures rely on what this code does exactly: ticks follow fixed, unit-tested rules (1-2-5 steps
//! chosen to cover the data, decades with 2–9 minor ticks on log axes, typographic minus signs),
//! and margins come from a table of sans-serif glyph widths, so no font file is read or needed.
//! The output has no randomness and no hash-order iteration, so the same input gives the same bytes
//! and a figure can be compared byte for byte with an earlier one (this crate's move out of the CLI
//! was checked that way); the SVG code is about 2,300 lines of std-only Rust without its tests,
//! and switching would change every figure's layout and add dependencies for nothing the figures
//! lack.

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

// The README's example is compiled and run as a doc test too.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
