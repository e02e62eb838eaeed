//! The blocked-force fit of a muscle: its force surface F(c, p_gauge) over chosen polynomial
//! terms (thesis Eq. 4.17 and its variants), from a table with contraction, pressure and force
//! columns, each checked against its plausible range first.

use super::fit::{FitError, SurfaceFit, fit_surface};
use super::polynomial::Terms;
use super::table::{DataTable, TableError};
use crate::plausibility::Quantity;
use crate::units::Dimension;

/// A blocked-force fit and the data it was fitted to, SI (m, Pa gauge, N).
#[derive(Debug, Clone)]
pub struct BlockedForceFit {
    /// Contraction per row, m.
    pub contraction: Vec<f64>,
    /// Gauge pressure per row, Pa.
    pub pressure_gauge: Vec<f64>,
    /// Measured force per row, N.
    pub force: Vec<f64>,
    /// The fitted surface F(c, p_gauge) and its quality.
    pub fit: SurfaceFit,
}

/// Why a blocked-force table cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlockedForceError {
    /// A column is missing, has the wrong unit, or a value out of its plausible range.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The least-squares fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// Fit F(c, p_gauge) over `terms` to `table`'s `contraction_*`, `pressure_*` and `force_*`
/// columns (thesis §4.3, Eq. 4.17 form when `terms` is `eq4.17`).
pub fn fit_blocked_force(table: &DataTable, terms: &Terms) -> Result<BlockedForceFit, BlockedForceError> {
    let contraction = table
        .plausible("contraction", Dimension::Length, Quantity::Contraction)?
        .to_vec();
    table.plausible("pressure", Dimension::Pressure, Quantity::MusclePressure)?;
    let pressure_gauge = table.gauge("pressure")?;
    let force = table
        .plausible("force", Dimension::Force, Quantity::MuscleForce)?
        .to_vec();
    let fit = fit_surface(&contraction, &pressure_gauge, &force, terms)?;
    Ok(BlockedForceFit {
        contraction,
        pressure_gauge,
        force,
        fit,
    })
}
