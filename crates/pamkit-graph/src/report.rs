//! What a solve reports: errors before and after, iterations, timing, why it stopped, and a
//! per-factor-kind breakdown of the remaining error — so a failed solve says *why*.

use std::fmt;
use std::time::Duration;

use super::variables::Key;

/// Why Levenberg–Marquardt stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum Termination {
    /// The total error fell to the absolute tolerance.
    ErrorBelowTolerance,
    /// An accepted step decreased the error by less than the relative tolerance.
    RelativeDecrease,
    /// The gradient `Jᵀr` (∞-norm, whitened) fell below its tolerance.
    SmallGradient,
    /// The step fell below the step tolerance relative to the parameters.
    SmallStep,
    /// The iteration limit was reached first.
    MaxIterations,
    /// No damping up to the maximum λ gave a step that lowers the error.
    LambdaTooLarge,
    /// `H + λD` stayed non-positive-definite after this many consecutive increases of λ.
    NotPositiveDefinite {
        /// Consecutive failed factorizations.
        attempts: usize,
    },
    /// A factor produced a non-finite residual or Jacobian at the current values.
    NonFinite {
        /// Index of the first such factor.
        factor: usize,
        /// Its kind.
        kind: &'static str,
    },
}

impl Termination {
    /// Whether the solver stopped at a (local) minimum rather than giving up.
    pub fn converged(&self) -> bool {
        matches!(
            self,
            Termination::ErrorBelowTolerance
                | Termination::RelativeDecrease
                | Termination::SmallGradient
                | Termination::SmallStep
        )
    }
}

impl fmt::Display for Termination {
    /// One-line reason.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Termination::ErrorBelowTolerance => write!(f, "converged: error below the absolute tolerance"),
            Termination::RelativeDecrease => write!(f, "converged: relative error decrease below tolerance"),
            Termination::SmallGradient => write!(f, "converged: gradient below tolerance"),
            Termination::SmallStep => write!(f, "converged: step below tolerance"),
            Termination::MaxIterations => write!(f, "stopped: iteration limit reached"),
            Termination::LambdaTooLarge => write!(f, "failed: no damping lowers the error (λ reached its maximum)"),
            Termination::NotPositiveDefinite { attempts } => {
                write!(
                    f,
                    "failed: normal equations not positive definite after {attempts} increases of λ"
                )
            }
            Termination::NonFinite { factor, kind } => {
                write!(
                    f,
                    "failed: factor #{factor} (`{kind}`) is not finite at the current values"
                )
            }
        }
    }
}

/// Remaining error of all factors of one kind.
#[derive(Debug, Clone, PartialEq)]
pub struct KindSummary {
    /// The factors' kind name.
    pub kind: &'static str,
    /// How many factors of this kind.
    pub factors: usize,
    /// Their total error `½ Σ ‖r/σ‖²`.
    pub error: f64,
    /// Largest whitened residual component `|rᵢ/σᵢ|` among them.
    pub max_abs_whitened: f64,
    /// Index (in the graph) of the factor holding it.
    pub worst_factor: usize,
    /// That factor's keys.
    pub worst_keys: Vec<Key>,
}

/// One attempted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// Outer iteration it belongs to (1-based).
    pub iteration: usize,
    /// Damping λ used.
    pub lambda: f64,
    /// Error before the step.
    pub error: f64,
    /// Error at the trial point (NaN if the system could not be factorized).
    pub trial_error: f64,
    /// Gain ratio ρ = actual / predicted decrease (NaN if not evaluated).
    pub gain_ratio: f64,
    /// ‖h‖₂ of the step (NaN if not computed).
    pub step_norm: f64,
    /// Whether the step was accepted.
    pub accepted: bool,
}

/// Result of one Levenberg–Marquardt solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// Total error at the initial values.
    pub initial_error: f64,
    /// Total error at the returned values.
    pub final_error: f64,
    /// Outer iterations (each solves the damped system at least once).
    pub iterations: usize,
    /// Steps accepted.
    pub accepted_steps: usize,
    /// Steps rejected (error did not decrease).
    pub rejected_steps: usize,
    /// Factorizations that failed as not positive definite (each followed by a larger λ).
    pub not_positive_definite: usize,
    /// Why the solve stopped.
    pub termination: Termination,
    /// Damping at the end.
    pub final_lambda: f64,
    /// ∞-norm of the whitened gradient at the end.
    pub final_gradient: f64,
    /// Wall time of the whole solve.
    pub time: Duration,
    /// Of which: linearizing factors.
    pub time_linearize: Duration,
    /// Of which: assembling the normal equations.
    pub time_assemble: Duration,
    /// Of which: numeric factorization and solve.
    pub time_solve: Duration,
    /// Of which: evaluating trial errors.
    pub time_evaluate: Duration,
    /// Symbolic analyses the solver has done since it was built (1: the pattern is reused).
    pub symbolic_analyses: usize,
    /// Numeric factorizations done in this solve.
    pub numeric_factorizations: usize,
    /// Variables and total tangent dimension solved for.
    pub variables: usize,
    /// Total tangent dimension (size of the normal equations).
    pub dimension: usize,
    /// Stored non-zeros of the upper triangle of `JᵀJ`.
    pub nonzeros: usize,
    /// Remaining error per factor kind, largest error first.
    pub by_kind: Vec<KindSummary>,
    /// Every attempted step, in order.
    pub steps: Vec<StepRecord>,
}

impl SolveReport {
    /// Whether the solve converged (see [`Termination::converged`]).
    pub fn converged(&self) -> bool {
        self.termination.converged()
    }

    /// Mean wall time per outer iteration.
    pub fn time_per_iteration(&self) -> Duration {
        self.time / u32::try_from(self.iterations.max(1)).unwrap_or(u32::MAX)
    }

    /// The factor kind with the largest whitened residual component, if any factor remains.
    pub fn worst_kind(&self) -> Option<&KindSummary> {
        self.by_kind
            .iter()
            .max_by(|a, b| a.max_abs_whitened.total_cmp(&b.max_abs_whitened))
    }
}

impl fmt::Display for SolveReport {
    /// Multi-line human summary with the per-kind table.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "Levenberg–Marquardt: {} after {} iterations ({} accepted, {} rejected, {} not PD) in {:.3?} ({:.3?}/iteration)",
            self.termination,
            self.iterations,
            self.accepted_steps,
            self.rejected_steps,
            self.not_positive_definite,
            self.time,
            self.time_per_iteration()
        )?;
        writeln!(
            f,
            "error {:.6e} → {:.6e}; |g|∞ = {:.3e}; λ = {:.3e}; {} variables, dimension {}, nnz {}",
            self.initial_error,
            self.final_error,
            self.final_gradient,
            self.final_lambda,
            self.variables,
            self.dimension,
            self.nonzeros
        )?;
        writeln!(
            f,
            "time: linearize {:.3?}, assemble {:.3?}, factorize+solve {:.3?}, evaluate {:.3?}; {} symbolic analyses, {} numeric factorizations",
            self.time_linearize,
            self.time_assemble,
            self.time_solve,
            self.time_evaluate,
            self.symbolic_analyses,
            self.numeric_factorizations
        )?;
        writeln!(
            f,
            "{:<20} {:>8} {:>14} {:>14}  worst factor",
            "kind", "factors", "error", "max |r/σ|"
        )?;
        for k in &self.by_kind {
            let keys: Vec<String> = k.worst_keys.iter().map(|x| x.to_string()).collect();
            writeln!(
                f,
                "{:<20} {:>8} {:>14.6e} {:>14.6e}  #{} [{}]",
                k.kind,
                k.factors,
                k.error,
                k.max_abs_whitened,
                k.worst_factor,
                keys.join(", ")
            )?;
        }
        Ok(())
    }
}
