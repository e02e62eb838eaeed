//! End-to-end tests of the Levenberg–Marquardt solver against known answers.

use nalgebra::{DMatrix, DVector};

use super::factors::{BetweenPose, BetweenScalar, Bounds, LinearScalar, Ordering, PriorScalar, PriorVector, Range};
use super::problems::{pose_loop, smoothing_chain};
use super::scalar::c;
use super::testing::assert_jacobians_match_fd;
use super::*;
use pamkit_spatial::se3_log;

/// Rosenbrock's function as residuals `[10(y − x²), 1 − x]`.
struct Rosenbrock {
    x: ScalarKey,
    y: ScalarKey,
    keys: [Key; 2],
    noise: Noise,
}

impl FactorBase for Rosenbrock {
    /// Kind name for reports.
    fn kind(&self) -> &'static str {
        "rosenbrock"
    }
    /// The factor's keys.
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Residual length.
    fn residual_dim(&self) -> usize {
        2
    }
    /// The noise model.
    fn noise(&self) -> &Noise {
        &self.noise
    }
}

impl Factor for Rosenbrock {
    const TANGENT_DIM: usize = 2;
    /// Rosenbrock residuals `[10(y − x²), 1 − x]`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let (a, b) = (x.scalar(self.x)?, x.scalar(self.y)?);
        r[0] = (b - a * a) * 10.0;
        r[1] = c::<T>(1.0) - a;
        Ok(())
    }
}

/// Analytic factor `r = exp(x) − 2` with a hand-written Jacobian.
struct ExpMinusTwo {
    x: ScalarKey,
    keys: [Key; 1],
    noise: Noise,
}

impl FactorBase for ExpMinusTwo {
    /// Kind name for reports.
    fn kind(&self) -> &'static str {
        "exp_minus_two"
    }
    /// The factor's keys.
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Residual length.
    fn residual_dim(&self) -> usize {
        1
    }
    /// The noise model.
    fn noise(&self) -> &Noise {
        &self.noise
    }
}

impl Linearize for ExpMinusTwo {
    /// Residual at `values`.
    fn evaluate(&self, values: &Values, r: &mut [f64]) -> Result<(), GraphError> {
        r[0] = values.scalar(self.x)?.exp() - 2.0;
        Ok(())
    }
    /// Residual and its hand-written Jacobian.
    fn linearize(&self, values: &Values, r: &mut [f64], jac: &mut [f64]) -> Result<(), GraphError> {
        let e = values.scalar(self.x)?.exp();
        r[0] = e - 2.0;
        jac[0] = e;
        Ok(())
    }
}

/// `r = √x`: not finite for x < 0.
struct Sqrt {
    x: ScalarKey,
    keys: [Key; 1],
    noise: Noise,
}

impl FactorBase for Sqrt {
    /// Kind name for reports.
    fn kind(&self) -> &'static str {
        "sqrt"
    }
    /// The factor's keys.
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Residual length.
    fn residual_dim(&self) -> usize {
        1
    }
    /// The noise model.
    fn noise(&self) -> &Noise {
        &self.noise
    }
}

impl Factor for Sqrt {
    const TANGENT_DIM: usize = 1;
    /// `r = √x`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r[0] = x.scalar(self.x)?.sqrt();
        Ok(())
    }
}

/// A factor that declares the wrong tangent dimension.
struct Misdeclared {
    x: ScalarKey,
    keys: [Key; 1],
    noise: Noise,
}

impl FactorBase for Misdeclared {
    /// Kind name for reports.
    fn kind(&self) -> &'static str {
        "misdeclared"
    }
    /// The factor's keys.
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Residual length.
    fn residual_dim(&self) -> usize {
        1
    }
    /// The noise model.
    fn noise(&self) -> &Noise {
        &self.noise
    }
}

impl Factor for Misdeclared {
    const TANGENT_DIM: usize = 3;
    /// `r = x` (declaring the wrong tangent dimension).
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r[0] = x.scalar(self.x)?;
        Ok(())
    }
}

/// A weighted linear least-squares problem is solved exactly by one undamped step (closed form `(AᵀWA)⁻¹AᵀWb`).
#[test]
fn linear_least_squares_is_solved_in_one_gauss_newton_step() {
    // Five unknowns, eight weighted linear equations (dynamic-size `linear` factors and priors).
    let a = DMatrix::from_row_slice(
        8,
        5,
        &[
            1.0, 2.0, 0.0, 0.0, -1.0, //
            0.0, 1.0, -1.0, 0.5, 0.0, //
            3.0, 0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 2.0, -1.0, 1.0, //
            1.0, 1.0, 1.0, 1.0, 1.0, //
            0.0, -2.0, 0.0, 1.0, 0.0, //
            1.0, 0.0, 0.0, 0.0, 3.0, //
            0.0, 0.5, 0.5, 0.0, -0.5,
        ],
    );
    let b = DVector::from_row_slice(&[1.0, -2.0, 0.5, 3.0, 1.0, -1.0, 2.0, 0.25]);
    let sigma = [0.5, 1.0, 2.0, 0.1, 1.0, 0.3, 1.0, 0.7];
    let mut values = Values::new();
    let keys: Vec<ScalarKey> = (0..5).map(|i| values.add_scalar(i as f64 - 2.0)).collect();
    let mut graph = Graph::new();
    for i in 0..8 {
        let row: Vec<f64> = (0..5).map(|j| a[(i, j)]).collect();
        graph.add(LinearScalar::new(&keys, &row, b[i], Noise::isotropic(1, sigma[i]).unwrap()).unwrap());
    }
    // Closed form: x = (AᵀWA)⁻¹AᵀWb with W = diag(1/σ²).
    let w = DMatrix::from_diagonal(&DVector::from_iterator(8, sigma.iter().map(|s| 1.0 / (s * s))));
    let normal = a.transpose() * &w * &a;
    let x_star = normal.clone().cholesky().unwrap().solve(&(a.transpose() * &w * &b));

    let params = LmParams {
        initial_lambda: 0.0,
        ..LmParams::default()
    };
    let mut v1 = values.clone();
    let report = optimize(&graph, &mut v1, params).unwrap();
    assert!(report.converged(), "{report}");
    assert_eq!(report.accepted_steps, 1, "{report}");
    assert_eq!(report.iterations, 1, "{report}");
    for (j, k) in keys.iter().enumerate() {
        assert!((v1.scalar(*k).unwrap() - x_star[j]).abs() < 1e-10, "x{j}");
    }
    let r = &b - &a * &x_star;
    let f_star = 0.5 * (0..8).map(|i| (r[i] / sigma[i]).powi(2)).sum::<f64>();
    assert!((report.final_error - f_star).abs() < 1e-10 * f_star.max(1.0));

    // The bare Gauss–Newton step is the closed form too, and can be taken in part: half the
    // step lands halfway (the problem is linear), and a step of 1 after it the rest.
    let mut solver = LmSolver::new(&graph, &values, LmParams::default()).unwrap();
    solver.gauss_newton_step(&graph, &values, 0.0).unwrap();
    for (j, k) in keys.iter().enumerate() {
        let h = solver.step_of(*k).unwrap();
        assert!((values.scalar(*k).unwrap() + h - x_star[j]).abs() < 1e-10, "x{j}");
    }
    let mut half = values.clone();
    solver.apply_step(&mut half, 0.5);
    for (j, k) in keys.iter().enumerate() {
        let mid = 0.5 * (values.scalar(*k).unwrap() + x_star[j]);
        assert!((half.scalar(*k).unwrap() - mid).abs() < 1e-10, "x{j}");
    }
    let unused = half.add_scalar(7.0);
    assert_eq!(solver.step_of(unused), None, "a variable no factor uses has no step");

    // With default damping it still reaches the closed form.
    let mut v2 = values.clone();
    let report = optimize(&graph, &mut v2, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    for (j, k) in keys.iter().enumerate() {
        assert!((v2.scalar(*k).unwrap() - x_star[j]).abs() < 1e-8, "x{j}");
    }
}

/// Rosenbrock as residuals reaches (1, 1) with either damping.
#[test]
fn rosenbrock_reaches_its_minimum() {
    let mut values = Values::new();
    let (x, y) = (values.add_scalar(-1.2), values.add_scalar(1.0));
    let f = Rosenbrock {
        x,
        y,
        keys: [x.into(), y.into()],
        noise: Noise::unit(2),
    };
    assert_jacobians_match_fd(&f, &values, 1e-7);
    let mut graph = Graph::new();
    graph.add(f);
    let start = values.clone();
    for damping in [
        Damping::Identity,
        Damping::Marquardt {
            min_diagonal: 1e-6,
            max_diagonal: 1e32,
        },
    ] {
        let mut values = start.clone();
        let params = LmParams {
            damping,
            ..LmParams::default()
        };
        let report = optimize(&graph, &mut values, params).unwrap();
        assert!(report.converged(), "{damping:?}: {report}");
        assert!((values.scalar(x).unwrap() - 1.0).abs() < 1e-8);
        assert!((values.scalar(y).unwrap() - 1.0).abs() < 1e-8);
        assert!(report.final_error < 1e-20, "{report}");
        assert!(report.initial_error > 1.0);
    }
}

/// An 8-pose SE(3) loop converges to the truth, its error falling by orders of magnitude to the χ² floor.
#[test]
fn pose_graph_loop_closes() {
    let problem = pose_loop(8, 7).unwrap();
    let (graph, mut values) = (problem.graph, problem.values);
    for f in graph.factors() {
        assert_jacobians_match_fd(f.as_ref(), &values, 1e-6);
    }
    // Marquardt's scale-invariant damping reaches the same minimum.
    let mut marquardt = values.clone();
    let params = LmParams {
        damping: Damping::Marquardt {
            min_diagonal: 1e-6,
            max_diagonal: 1e32,
        },
        ..LmParams::default()
    };
    let report_m = optimize(&graph, &mut marquardt, params).unwrap();
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged() && report_m.converged(), "{report}\n{report_m}");
    assert!((report.final_error - report_m.final_error).abs() < 1e-6 * report.final_error);
    assert!(report.final_error < 1e-3 * report.initial_error, "{report}");
    assert!(report.initial_error > 1e3, "{report}");
    // The solution is the truth up to measurement noise (σ 1–2 cm / 0.01 rad over 8 steps).
    for (k, t) in problem.keys.iter().zip(&problem.truth) {
        let e = se3_log(&t.inverse().compose(&values.pose(*k).unwrap()));
        assert!(e.norm() < 0.1, "pose {k} off by {e}");
    }
    // What is left is measurement noise: 54 residuals, 48 unknowns ⇒ 2F ~ χ²₆ (mean 6).
    assert!(report.final_error < 15.0, "{report}");
}

/// σ = 1e-6 constraints (linear and a circle) hold to 1e-6 at the constrained optimum.
#[test]
fn constraints_with_tiny_sigma_hold_to_1e_6() {
    // Linear: priors want (0, 3), the constraint says x1 − x0 = 1 ⇒ (1, 2).
    let mut values = Values::new();
    let (x0, x1) = (values.add_scalar(0.0), values.add_scalar(0.0));
    let mut graph = Graph::new();
    graph.add(PriorScalar::new(x0, 0.0, Noise::unit(1)).unwrap());
    graph.add(PriorScalar::new(x1, 3.0, Noise::unit(1)).unwrap());
    graph.add(BetweenScalar::new(x0, x1, 1.0, Noise::constraint(1)).unwrap());
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    let (a, b) = (values.scalar(x0).unwrap(), values.scalar(x1).unwrap());
    assert!((b - a - 1.0).abs() < 1e-6);
    assert!((a - 1.0).abs() < 1e-5 && (b - 2.0).abs() < 1e-5, "({a}, {b})");

    // Nonlinear: a point pulled towards (2, 0.5) but constrained to the unit circle.
    let mut values = Values::new();
    let origin = values.add_vector([0.0, 0.0]);
    let p = values.add_vector([2.0, 0.5]);
    let mut graph = Graph::new();
    graph.add(PriorVector::new(origin, [0.0, 0.0], Noise::constraint(2)).unwrap());
    graph.add(PriorVector::new(p, [2.0, 0.5], Noise::unit(2)).unwrap());
    graph.add(Range::new(origin, p, 1.0, Noise::constraint(1)).unwrap());
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    let q = values.vector(p).unwrap();
    let o = values.vector(origin).unwrap();
    let d = ((q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2)).sqrt();
    assert!((d - 1.0).abs() < 1e-6, "distance {d}");
    // The closest point of the circle to (2, 0.5) is along that direction.
    let n = (4.25f64).sqrt();
    assert!((q[0] - 2.0 / n).abs() < 1e-5 && (q[1] - 0.5 / n).abs() < 1e-5, "{q:?}");
}

/// Bound and ordering penalties hold scalars at the bound and apart by the gap.
#[test]
fn bounds_and_ordering_hold_valve_times_in_place() {
    // A prior pulls t to 5 s; bounds [0, 1] (σ = 1e-6) hold it at the upper bound.
    let mut values = Values::new();
    let t = values.add_scalar(0.5);
    let mut graph = Graph::new();
    graph.add(PriorScalar::new(t, 5.0, Noise::unit(1)).unwrap());
    graph.add(Bounds::new(t, 0.0, 1.0, Noise::constraint(1)).unwrap());
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    let x = values.scalar(t).unwrap();
    assert!(x <= 1.0 + 1e-6 && x > 1.0 - 1e-6, "t = {x}");

    // Open/close times wanting the wrong order are pushed apart by the ordering gap.
    let mut values = Values::new();
    let (open, close) = (values.add_scalar(0.0), values.add_scalar(0.0));
    let mut graph = Graph::new();
    graph.add(PriorScalar::new(open, 0.30, Noise::isotropic(1, 0.1).unwrap()).unwrap());
    graph.add(PriorScalar::new(close, 0.20, Noise::isotropic(1, 0.1).unwrap()).unwrap());
    graph.add(Ordering::new(open, close, 0.05, Noise::constraint(1)).unwrap());
    for k in [open, close] {
        graph.add(Bounds::new(k, 0.0, 0.4, Noise::constraint(1)).unwrap());
    }
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    let (o, c) = (values.scalar(open).unwrap(), values.scalar(close).unwrap());
    assert!(c - o >= 0.05 - 1e-6, "open {o}, close {c}");
    // Symmetric pull: both move by the same amount, to 0.225 and 0.275.
    assert!(
        (o - 0.225).abs() < 1e-5 && (c - 0.275).abs() < 1e-5,
        "open {o}, close {c}"
    );
}

/// The same solve on 1- and 2-thread rayon pools gives bit-identical values and traces.
#[test]
fn results_are_bit_identical_on_one_and_two_threads() {
    let solve = |threads: usize| {
        let problem = smoothing_chain(2000, 3).unwrap();
        let mut values = problem.values;
        let params = LmParams {
            parallel_min_factors: 1,
            ..LmParams::default()
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let report = pool.install(|| optimize(&problem.graph, &mut values, params)).unwrap();
        let bits: Vec<u64> = problem
            .keys
            .iter()
            .map(|k| values.scalar(*k).unwrap().to_bits())
            .collect();
        (report, bits)
    };
    let (r1, b1) = solve(1);
    let (r2, b2) = solve(2);
    assert!(r1.converged(), "{r1}");
    assert_eq!(b1, b2);
    assert_eq!(r1.final_error.to_bits(), r2.final_error.to_bits());
    assert_eq!(r1.iterations, r2.iterations);
    assert_eq!(r1.steps, r2.steps);
}

/// The 2000-variable chain converges to its χ² floor near the truth.
#[test]
fn smoothing_chain_converges_near_the_truth() {
    let problem = smoothing_chain(2000, 11).unwrap();
    assert_eq!(problem.graph.len(), 4000);
    let mut values = problem.values;
    let report = optimize(&problem.graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    // At the optimum ½χ² has m − n = 4000 − 2000 degrees of freedom: 2F ≈ 2000 ± 63.
    assert!(
        (2.0 * report.final_error - 2000.0).abs() < 5.0 * (2.0 * 2000.0f64).sqrt(),
        "{report}"
    );
    assert!(report.final_error < 1e-2 * report.initial_error, "{report}");
    let rms = (problem
        .keys
        .iter()
        .zip(&problem.truth)
        .map(|(k, t)| (values.scalar(*k).unwrap() - t).powi(2))
        .sum::<f64>()
        / 2000.0)
        .sqrt();
    assert!(rms < 0.05, "rms error {rms}");
}

/// One symbolic analysis serves all iterations and later solves; a changed graph is refused.
#[test]
fn symbolic_analysis_is_done_once_and_reused() {
    let problem = pose_loop(10, 2).unwrap();
    let mut values = problem.values.clone();
    let mut solver = LmSolver::new(&problem.graph, &values, LmParams::default()).unwrap();
    assert_eq!(solver.symbolic_analyses(), 1);
    let report = solver.solve(&problem.graph, &mut values).unwrap();
    assert!(report.converged(), "{report}");
    assert!(
        report.numeric_factorizations >= report.iterations && report.iterations > 2,
        "{report}"
    );
    assert_eq!(report.symbolic_analyses, 1);
    // Solving again from a fresh start reuses the same analysis.
    let mut again = problem.values.clone();
    let report2 = solver.solve(&problem.graph, &mut again).unwrap();
    assert_eq!(report2.symbolic_analyses, 1);
    assert_eq!(solver.symbolic_analyses(), 1);
    assert_eq!(report2.final_error.to_bits(), report.final_error.to_bits());

    // A solver refuses a graph whose structure changed.
    let mut bigger = pose_loop(10, 2).unwrap();
    bigger.graph.add(
        BetweenPose::new(
            bigger.keys[0],
            bigger.keys[5],
            pamkit_spatial::Pose::identity(),
            Noise::unit(6),
        )
        .unwrap(),
    );
    let err = solver.solve(&bigger.graph, &mut again).unwrap_err();
    assert!(matches!(err, GraphError::StructureMismatch { .. }), "{err}");
}

/// A singular system raises λ and retries, or ends with a clear termination when retries are exhausted.
#[test]
fn not_positive_definite_systems_raise_lambda_or_fail_clearly() {
    // `u` only has a bound it satisfies, so its column of J is zero: with λ = 0 the system is
    // singular; the solver must raise λ and carry on.
    let build = || {
        let mut values = Values::new();
        let u = values.add_scalar(0.5);
        let x = values.add_scalar(3.0);
        let mut graph = Graph::new();
        graph.add(Bounds::new(u, 0.0, 1.0, Noise::unit(1)).unwrap());
        graph.add(PriorScalar::new(x, 1.0, Noise::unit(1)).unwrap());
        (graph, values, x)
    };
    let (graph, mut values, x) = build();
    let params = LmParams {
        initial_lambda: 0.0,
        ..LmParams::default()
    };
    let report = optimize(&graph, &mut values, params.clone()).unwrap();
    assert!(report.not_positive_definite >= 1, "{report}");
    assert!(report.converged(), "{report}");
    assert!((values.scalar(x).unwrap() - 1.0).abs() < 1e-9);

    // Allowing no retries turns the same situation into a clear failure, not a panic.
    let (graph, mut values, _) = build();
    let report = optimize(
        &graph,
        &mut values,
        LmParams {
            max_not_positive_definite: 0,
            ..params
        },
    )
    .unwrap();
    assert_eq!(report.termination, Termination::NotPositiveDefinite { attempts: 1 });
    assert!(!report.converged());
    assert!(report.to_string().contains("not positive definite"), "{report}");
}

/// With one wrong loop closure, the report names its kind and the factor itself as worst.
#[test]
fn a_failed_fit_names_the_factor_kind_to_blame() {
    // One loop closure is wrong by a metre: the between factors carry the error and the
    // worst one is that closure.
    let mut problem = pose_loop(6, 5).unwrap();
    let wrong = pamkit_spatial::Pose::from_translation(nalgebra::Vector3::new(1.0, 0.0, 0.0));
    let bad = problem.graph.add(
        BetweenPose::new(
            problem.keys[0],
            problem.keys[3],
            wrong,
            Noise::isotropic(6, 0.01).unwrap(),
        )
        .unwrap(),
    );
    let mut values = problem.values;
    let report = optimize(&problem.graph, &mut values, LmParams::default()).unwrap();
    assert_eq!(report.by_kind[0].kind, "between_pose", "{report}");
    let worst = report.worst_kind().unwrap();
    assert_eq!(worst.kind, "between_pose");
    assert_eq!(worst.worst_factor, bad, "{report}");
    assert_eq!(
        worst.worst_keys,
        vec![Key::from(problem.keys[0]), Key::from(problem.keys[3])]
    );
    assert!(report.final_error > 100.0, "{report}");
    let text = report.to_string();
    assert!(text.contains("between_pose") && text.contains("prior_pose"), "{text}");
}

/// A factor with a hand-written Jacobian passes the FD check and solves.
#[test]
fn analytic_factors_solve_alongside_automatic_ones() {
    let mut values = Values::new();
    let x = values.add_scalar(0.0);
    let f = ExpMinusTwo {
        x,
        keys: [x.into()],
        noise: Noise::unit(1),
    };
    assert_jacobians_match_fd(&f, &values, 1e-8);
    let mut graph = Graph::new();
    graph.add(f);
    graph.add(PriorScalar::new(x, 2f64.ln(), Noise::unit(1)).unwrap());
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert!(report.converged(), "{report}");
    assert!((values.scalar(x).unwrap() - 2f64.ln()).abs() < 1e-9);
}

/// Non-finite factors, foreign keys, misdeclared dimensions and empty graphs neither panic nor mislead.
#[test]
fn bad_inputs_are_typed_errors_or_reported_terminations() {
    // Non-finite residual at the start: a termination naming the factor.
    let mut values = Values::new();
    let x = values.add_scalar(-1.0);
    let mut graph = Graph::new();
    graph.add(PriorScalar::new(x, 0.0, Noise::unit(1)).unwrap());
    graph.add(Sqrt {
        x,
        keys: [x.into()],
        noise: Noise::unit(1),
    });
    let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
    assert_eq!(
        report.termination,
        Termination::NonFinite {
            factor: 1,
            kind: "sqrt"
        }
    );

    // A key from another container.
    let mut other = Values::new();
    other.add_scalar(0.0);
    let stranger = other.add_scalar(0.0);
    let mut graph = Graph::new();
    graph.add(PriorScalar::new(stranger, 0.0, Noise::unit(1)).unwrap());
    let mut small = Values::new();
    small.add_scalar(0.0);
    assert!(matches!(
        optimize(&graph, &mut small, LmParams::default()),
        Err(GraphError::UnknownKey { len: 1, .. })
    ));

    // A factor declaring the wrong tangent dimension.
    let mut values = Values::new();
    let x = values.add_scalar(1.0);
    let mut graph = Graph::new();
    graph.add(Misdeclared {
        x,
        keys: [x.into()],
        noise: Noise::unit(1),
    });
    let err = optimize(&graph, &mut values, LmParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            GraphError::DimensionMismatch {
                expected: 3,
                found: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("misdeclared"), "{err}");

    // An empty graph is trivially at its minimum.
    let mut values = Values::new();
    values.add_scalar(1.0);
    let report = optimize(&Graph::new(), &mut values, LmParams::default()).unwrap();
    assert!(report.converged() && report.final_error == 0.0, "{report}");
}
