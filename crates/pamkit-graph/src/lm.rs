//! Sparse Levenberg–Marquardt on a factor graph (Madsen, Nielsen & Tingleff 2004, Alg. 3.16,
//! with Nielsen's 1999 damping update).
//!
//! Each iteration linearizes every factor (whitened, in parallel with rayon for large graphs;
//! each factor writes only its own slot and all sums run in factor order, so results are
//! bit-identical for any thread count), assembles `H = JᵀJ`, `g = Jᵀr` and solves
//!
//! ```text
//! (H + λ D) h = −g
//! ```
//!
//! with `D = I` by default ([`Damping::Identity`], Levenberg's damping in whitened units, as
//! GTSAM — the thesis's optimizer — does) or `D = clamp(diag H)` ([`Damping::Marquardt`],
//! scale-invariant, clamped as in Ceres). The default matters for graphs that mix σ ≈ 1e-6
//! constraints with σ ≈ 1 costs: Marquardt's `λ diag H` scales with the constraint weights
//! (~1e12) and drowns the soft factors until λ has fallen by as many orders of magnitude,
//! while `λ I` leaves the stiff directions Gauss–Newton-like and damps only what is weak.
//!
//! The step is accepted when the error decreases; the gain ratio
//! `ρ = (F(x) − F(x ⊞ h)) / (½ hᵀ(λDh − g))` then scales λ by `max(1/3, 1 − (2ρ − 1)³)`,
//! otherwise λ is multiplied by ν and ν doubled (Nielsen 1999). A factorization that is not
//! positive definite raises λ the same way and retries; too many in a row end the solve with
//! [`Termination::NotPositiveDefinite`] instead of a panic.

use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::error::GraphError;
use super::factor_graph::Graph;
use super::report::{KindSummary, SolveReport, StepRecord, Termination};
use super::sparse::{FactorSlot, Layout, NormalEquations, build};
use super::variables::{Key, MAX_VECTOR_DIM, ScalarKey, Values, VarKind};

/// Fewest factors per rayon task, so tiny factors are not split into one task each.
const PARALLEL_CHUNK: usize = 32;

/// λ used when a zero damping must be increased (multiplicative updates cannot leave 0).
const LAMBDA_RESTART: f64 = 1e-9;

/// The damping matrix D of `(H + λD) h = −g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// `D = I` (Levenberg; λ in whitened units). The default.
    Identity,
    /// `D = clamp(diag H, min_diagonal, max_diagonal)` (Marquardt; scale-invariant).
    Marquardt {
        /// Lower clamp, keeping variables without curvature damped.
        min_diagonal: f64,
        /// Upper clamp.
        max_diagonal: f64,
    },
}

/// Tuning of the solver; the defaults suit problems whose whitened residuals are O(1).
#[derive(Debug, Clone, PartialEq)]
pub struct LmParams {
    /// Maximum outer iterations.
    pub max_iterations: usize,
    /// Damping matrix D.
    pub damping: Damping,
    /// Initial damping λ₀; 0 makes the first step Gauss–Newton.
    pub initial_lambda: f64,
    /// Give up when λ exceeds this.
    pub max_lambda: f64,
    /// λ never falls below this after a good step (0: no floor). A floor just above where the
    /// factorization stops being positive definite saves the failed factorizations of
    /// bouncing off it on graphs with weakly determined directions.
    pub min_lambda: f64,
    /// Stop when an accepted step lowers the error by less than this fraction.
    pub relative_error_tol: f64,
    /// Stop when the total error is at most this.
    pub absolute_error_tol: f64,
    /// Stop when ‖Jᵀr‖∞ (whitened) is at most this.
    pub gradient_tol: f64,
    /// Stop when ‖h‖ ≤ step_tol·(‖x‖ + step_tol).
    pub step_tol: f64,
    /// Consecutive non-positive-definite factorizations tolerated before giving up.
    pub max_not_positive_definite: usize,
    /// Linearize in parallel (rayon) when the graph has at least this many factors.
    pub parallel_min_factors: usize,
}

impl Default for LmParams {
    /// Defaults: 100 iterations, `D = I`, λ₀ = 1e-5 (GTSAM's), tolerances 1e-10.
    fn default() -> Self {
        Self {
            max_iterations: 100,
            damping: Damping::Identity,
            initial_lambda: 1e-5,
            max_lambda: 1e16,
            min_lambda: 0.0,
            relative_error_tol: 1e-10,
            absolute_error_tol: 0.0,
            gradient_tol: 1e-10,
            step_tol: 1e-10,
            max_not_positive_definite: 10,
            parallel_min_factors: 256,
        }
    }
}

/// A Levenberg–Marquardt solver bound to one graph structure: the layout, per-factor
/// storage, sparsity pattern and symbolic Cholesky analysis are built once in [`LmSolver::new`]
/// and reused by every iteration and every later [`LmSolver::solve`] on the same structure.
#[derive(Debug)]
pub struct LmSolver {
    params: LmParams,
    layout: Layout,
    slots: Vec<FactorSlot>,
    normal: NormalEquations,
    kinds: Vec<VarKind>,
    step: Vec<f64>,
    trial: Values,
}

/// Time spent in each phase of a solve.
#[derive(Debug, Default, Clone, Copy)]
struct Timing {
    linearize: Duration,
    assemble: Duration,
    solve: Duration,
    evaluate: Duration,
}

impl LmSolver {
    /// Validate `graph` against `values` and build the reusable structure (one symbolic analysis).
    pub fn new(graph: &Graph, values: &Values, params: LmParams) -> Result<Self, GraphError> {
        let (layout, slots, normal) = build(graph, values)?;
        Ok(Self {
            params,
            step: vec![0.0; layout.dim],
            kinds: values.variables().iter().map(|v| v.kind()).collect(),
            layout,
            slots,
            normal,
            trial: values.clone(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &LmParams {
        &self.params
    }

    /// Replace the parameters (the structure is kept).
    pub fn set_params(&mut self, params: LmParams) {
        self.params = params;
    }

    /// Symbolic analyses done so far (1 for the solver's lifetime).
    pub fn symbolic_analyses(&self) -> usize {
        self.normal.analyses
    }

    /// Whether `graph` and `values` have the structure this solver was built for, so that it
    /// (and its symbolic analysis) can solve them.
    pub fn fits(&self, graph: &Graph, values: &Values) -> bool {
        self.check_structure(graph, values).is_ok()
    }

    /// Check that `graph` and `values` still have the structure this solver was built for.
    fn check_structure(&self, graph: &Graph, values: &Values) -> Result<(), GraphError> {
        if graph.len() != self.slots.len() {
            return Err(GraphError::StructureMismatch {
                reason: format!(
                    "solver built for {} factors, graph has {}",
                    self.slots.len(),
                    graph.len()
                ),
            });
        }
        if values.len() != self.kinds.len() {
            return Err(GraphError::StructureMismatch {
                reason: format!(
                    "solver built for {} variables, values hold {}",
                    self.kinds.len(),
                    values.len()
                ),
            });
        }
        for (i, (v, k)) in values.variables().iter().zip(&self.kinds).enumerate() {
            if v.kind() != *k {
                return Err(GraphError::StructureMismatch {
                    reason: format!("variable {i} was a {k} and is now a {}", v.kind()),
                });
            }
        }
        for (i, (f, s)) in graph.factors().iter().zip(&self.slots).enumerate() {
            if f.keys() != s.keys.as_slice() || f.residual_dim() != s.m || f.noise().dim() != s.m {
                return Err(GraphError::StructureMismatch {
                    reason: format!(
                        "factor #{i} (`{}`) changed its keys, residual size or noise size",
                        f.kind()
                    ),
                });
            }
        }
        Ok(())
    }

    /// Whether to use rayon for per-factor passes.
    fn parallel(&self) -> bool {
        self.slots.len() >= self.params.parallel_min_factors
    }

    /// Linearize every factor at `values` into its slot; first error in factor order.
    fn linearize_all(&mut self, graph: &Graph, values: &Values) -> Result<(), GraphError> {
        let factors = graph.factors();
        if self.parallel() {
            self.slots
                .par_iter_mut()
                .zip(factors.par_iter())
                .with_min_len(PARALLEL_CHUNK)
                .for_each(|(s, f)| s.linearize(f.as_ref(), values));
        } else {
            self.slots
                .iter_mut()
                .zip(factors)
                .for_each(|(s, f)| s.linearize(f.as_ref(), values));
        }
        first_failure(&mut self.slots)
    }

    /// Evaluate every factor at the trial values; total error summed in factor order.
    fn evaluate_trial(&mut self, graph: &Graph) -> Result<f64, GraphError> {
        let parallel = self.parallel();
        let trial = &self.trial;
        let factors = graph.factors();
        if parallel {
            self.slots
                .par_iter_mut()
                .zip(factors.par_iter())
                .with_min_len(PARALLEL_CHUNK)
                .for_each(|(s, f)| s.evaluate_trial(f.as_ref(), trial));
        } else {
            self.slots
                .iter_mut()
                .zip(factors)
                .for_each(|(s, f)| s.evaluate_trial(f.as_ref(), trial));
        }
        first_failure(&mut self.slots)?;
        Ok(self.slots.iter().map(|s| s.trial_error).sum())
    }

    /// Total error of the current slots, in factor order.
    fn current_error(&self) -> f64 {
        self.slots.iter().map(|s| s.error).sum()
    }

    /// First factor whose last linearization was not finite.
    fn non_finite(&self, graph: &Graph) -> Option<Termination> {
        self.slots
            .iter()
            .position(|s| s.non_finite)
            .map(|i| Termination::NonFinite {
                factor: i,
                kind: graph.factors()[i].kind(),
            })
    }

    /// `‖x‖₂` over the used variables' stored parameters.
    fn parameter_norm(&self, values: &Values) -> f64 {
        let vars = values.variables();
        self.layout
            .used
            .iter()
            .map(|&i| vars[i].norm_squared())
            .sum::<f64>()
            .sqrt()
    }

    /// Write `x ⊞ h` into the trial values.
    fn retract_into_trial(&mut self, values: &Values) {
        self.trial.clone_from(values);
        let vars = values.variables();
        for &i in &self.layout.used {
            if let Some(off) = self.layout.offsets[i] {
                let d = vars[i].tangent_dim();
                self.trial.retract_index(i, &self.step[off..off + d]);
            }
        }
    }

    /// Compute the damped Gauss–Newton step `h = −(H + λD)⁻¹ g` at `values` without taking it
    /// (no acceptance test): for feasible-path methods that scale the step and then restore
    /// feasibility themselves. λ is raised 10× (up to 8 times) if the system is not positive
    /// definite; returns the λ used. Read the step with [`LmSolver::step_of`], take it with
    /// [`LmSolver::apply_step`].
    pub fn gauss_newton_step(&mut self, graph: &Graph, values: &Values, lambda: f64) -> Result<f64, GraphError> {
        self.check_structure(graph, values)?;
        self.linearize_all(graph, values)?;
        if let Some(Termination::NonFinite { factor, kind }) = self.non_finite(graph) {
            return Err(GraphError::InvalidParameter {
                factor: kind,
                reason: format!("factor #{factor} is not finite at the linearization point"),
            });
        }
        self.normal.assemble(&self.slots);
        let mut lambda = lambda.max(1e-300);
        for _ in 0..=8 {
            if self.normal.factorize(lambda, self.params.damping) {
                for (h, g) in self.step.iter_mut().zip(&self.normal.gradient) {
                    *h = -g;
                }
                self.normal.solve_in_place(&mut self.step);
                if self.step.iter().all(|h| h.is_finite()) {
                    return Ok(lambda);
                }
            }
            lambda *= 10.0;
        }
        Err(GraphError::InvalidParameter {
            factor: "gauss_newton_step",
            reason: format!("the normal equations are not positive definite even with λ = {lambda:e}"),
        })
    }

    /// The last computed step's component for scalar `key` (None if no factor uses it).
    pub fn step_of(&self, key: ScalarKey) -> Option<f64> {
        self.layout
            .offsets
            .get(Key::from(key).index())
            .copied()
            .flatten()
            .map(|o| self.step[o])
    }

    /// `values ← values ⊞ scale·h` with the last computed step h.
    pub fn apply_step(&mut self, values: &mut Values, scale: f64) {
        let mut delta = [0.0; MAX_VECTOR_DIM];
        for &i in &self.layout.used {
            let (Some(off), Some(v)) = (self.layout.offsets[i], values.variables().get(i)) else {
                continue;
            };
            let d = v.tangent_dim();
            for (x, h) in delta.iter_mut().zip(&self.step[off..off + d]) {
                *x = h * scale;
            }
            values.retract_index(i, &delta[..d]);
        }
    }

    /// Minimize `½ Σ ‖r/σ‖²` over `values` (updated in place), from their current contents.
    pub fn solve(&mut self, graph: &Graph, values: &mut Values) -> Result<SolveReport, GraphError> {
        self.check_structure(graph, values)?;
        let start = Instant::now();
        let p = self.params.clone();
        let factorizations_before = self.normal.factorizations;
        let mut t = Timing::default();
        let mut steps = Vec::with_capacity(p.max_iterations.min(1024));
        let (mut iterations, mut accepted, mut rejected, mut not_pd) = (0, 0, 0, 0);

        let t0 = Instant::now();
        self.linearize_all(graph, values)?;
        t.linearize += t0.elapsed();
        let initial_error = self.current_error();
        let mut error = initial_error;
        let mut lambda = p.initial_lambda.max(0.0);
        let mut nu = 2.0;

        let termination = 'outer: {
            if let Some(bad) = self.non_finite(graph) {
                break 'outer bad;
            }
            let t0 = Instant::now();
            self.normal.assemble(&self.slots);
            t.assemble += t0.elapsed();
            loop {
                if error <= p.absolute_error_tol {
                    break 'outer Termination::ErrorBelowTolerance;
                }
                if inf_norm(&self.normal.gradient) <= p.gradient_tol {
                    break 'outer Termination::SmallGradient;
                }
                if iterations >= p.max_iterations {
                    break 'outer Termination::MaxIterations;
                }
                iterations += 1;
                let x_norm = self.parameter_norm(values);
                let mut consecutive_not_pd = 0;
                loop {
                    let t0 = Instant::now();
                    let ok = self.normal.factorize(lambda, p.damping);
                    if ok {
                        for (h, g) in self.step.iter_mut().zip(&self.normal.gradient) {
                            *h = -g;
                        }
                        self.normal.solve_in_place(&mut self.step);
                    }
                    t.solve += t0.elapsed();
                    if !ok || self.step.iter().any(|h| !h.is_finite()) {
                        not_pd += 1;
                        consecutive_not_pd += 1;
                        steps.push(StepRecord {
                            iteration: iterations,
                            lambda,
                            error,
                            trial_error: f64::NAN,
                            gain_ratio: f64::NAN,
                            step_norm: f64::NAN,
                            accepted: false,
                        });
                        if consecutive_not_pd > p.max_not_positive_definite {
                            break 'outer Termination::NotPositiveDefinite {
                                attempts: consecutive_not_pd,
                            };
                        }
                        (lambda, nu) = increase(lambda, nu);
                        if lambda > p.max_lambda {
                            break 'outer Termination::NotPositiveDefinite {
                                attempts: consecutive_not_pd,
                            };
                        }
                        continue;
                    }
                    consecutive_not_pd = 0;
                    let step_norm = self.step.iter().map(|h| h * h).sum::<f64>().sqrt();
                    if step_norm <= p.step_tol * (x_norm + p.step_tol) {
                        break 'outer Termination::SmallStep;
                    }
                    let t0 = Instant::now();
                    self.retract_into_trial(values);
                    let trial_error = self.evaluate_trial(graph)?;
                    t.evaluate += t0.elapsed();
                    // Predicted decrease of the linear model: ½ hᵀ(λ D h − g).
                    let predicted = 0.5
                        * self
                            .step
                            .iter()
                            .zip(&self.normal.scaling)
                            .zip(&self.normal.gradient)
                            .map(|((h, d), g)| h * (lambda * d * h - g))
                            .sum::<f64>();
                    let actual = error - trial_error;
                    let rho = if predicted > 0.0 { actual / predicted } else { f64::NAN };
                    let accept = trial_error.is_finite() && actual > 0.0;
                    steps.push(StepRecord {
                        iteration: iterations,
                        lambda,
                        error,
                        trial_error,
                        gain_ratio: rho,
                        step_norm,
                        accepted: accept,
                    });
                    if accept {
                        accepted += 1;
                        std::mem::swap(values, &mut self.trial);
                        let previous = error;
                        error = trial_error;
                        // Nielsen: shrink λ by up to 3× after a good step; ρ unknown ⇒ treat as poor.
                        let r = if rho.is_finite() { rho.min(1.0) } else { 1e-3 };
                        lambda = (lambda * f64::max(1.0 / 3.0, 1.0 - (2.0 * r - 1.0).powi(3))).max(p.min_lambda);
                        nu = 2.0;
                        let t0 = Instant::now();
                        self.linearize_all(graph, values)?;
                        t.linearize += t0.elapsed();
                        if let Some(bad) = self.non_finite(graph) {
                            break 'outer bad;
                        }
                        let t0 = Instant::now();
                        self.normal.assemble(&self.slots);
                        t.assemble += t0.elapsed();
                        if previous - error <= p.relative_error_tol * previous {
                            break 'outer Termination::RelativeDecrease;
                        }
                        break;
                    }
                    rejected += 1;
                    (lambda, nu) = increase(lambda, nu);
                    if lambda > p.max_lambda {
                        break 'outer Termination::LambdaTooLarge;
                    }
                }
            }
        };

        Ok(SolveReport {
            initial_error,
            final_error: error,
            iterations,
            accepted_steps: accepted,
            rejected_steps: rejected,
            not_positive_definite: not_pd,
            termination,
            final_lambda: lambda,
            final_gradient: inf_norm(&self.normal.gradient),
            time: start.elapsed(),
            time_linearize: t.linearize,
            time_assemble: t.assemble,
            time_solve: t.solve,
            time_evaluate: t.evaluate,
            symbolic_analyses: self.normal.analyses,
            numeric_factorizations: self.normal.factorizations - factorizations_before,
            variables: self.layout.used.len(),
            dimension: self.layout.dim,
            nonzeros: self.normal.nnz(),
            by_kind: by_kind(graph, &self.slots),
            steps,
        })
    }
}

/// Build a solver and run it once: the convenient entry point.
pub fn optimize(graph: &Graph, values: &mut Values, params: LmParams) -> Result<SolveReport, GraphError> {
    LmSolver::new(graph, values, params)?.solve(graph, values)
}

/// Nielsen's increase after a rejected step or failed factorization: `λ ← λν, ν ← 2ν`.
fn increase(lambda: f64, nu: f64) -> (f64, f64) {
    let l = if lambda > 0.0 { lambda * nu } else { LAMBDA_RESTART };
    (l, nu * 2.0)
}

/// ∞-norm of a vector (0 for an empty one).
fn inf_norm(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Take the first error recorded by a per-factor pass, in factor order.
fn first_failure(slots: &mut [FactorSlot]) -> Result<(), GraphError> {
    let mut first = None;
    for s in slots.iter_mut() {
        if let Some(e) = s.failure.take() {
            first.get_or_insert(e);
        }
    }
    first.map_or(Ok(()), Err)
}

/// Per-kind error breakdown of the current slots, largest error first.
fn by_kind(graph: &Graph, slots: &[FactorSlot]) -> Vec<KindSummary> {
    let mut out: Vec<KindSummary> = Vec::new();
    for (i, (f, s)) in graph.factors().iter().zip(slots).enumerate() {
        let worst = s.r.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        let entry = match out.iter_mut().position(|k| k.kind == f.kind()) {
            Some(j) => &mut out[j],
            None => {
                out.push(KindSummary {
                    kind: f.kind(),
                    factors: 0,
                    error: 0.0,
                    max_abs_whitened: -1.0,
                    worst_factor: i,
                    worst_keys: Vec::new(),
                });
                let last = out.len() - 1;
                &mut out[last]
            }
        };
        entry.factors += 1;
        entry.error += s.error;
        if worst > entry.max_abs_whitened {
            entry.max_abs_whitened = worst;
            entry.worst_factor = i;
            entry.worst_keys = s.keys.clone();
        }
    }
    out.sort_by(|a, b| b.error.total_cmp(&a.error));
    out
}
