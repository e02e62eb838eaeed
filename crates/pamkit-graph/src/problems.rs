//! Synthetic, seeded test problems for the solver's tests and benchmark: a 1-D trajectory
//! smoothing chain with nonlinear measurements, and a planar SE(3) pose-graph loop.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::GraphError;
use super::factor_graph::Graph;
use super::factors::{BetweenPose, BetweenScalar, Polynomial, PriorPose, PriorScalar};
use super::noise::Noise;
use super::variables::{PoseKey, ScalarKey, Values};
use pamkit_spatial::{Pose, Twist, se3_exp};

/// A built problem: the graph, initial values, the variables' keys and their true values.
#[derive(Debug)]
pub struct Problem<K, V> {
    /// The factors.
    pub graph: Graph,
    /// Initial values (not the truth).
    pub values: Values,
    /// Keys of the variables, in order.
    pub keys: Vec<K>,
    /// Ground truth the measurements were generated from.
    pub truth: Vec<V>,
}

/// Standard normal sample by Box–Muller from two uniform draws.
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Measurement model of [`smoothing_chain`]: `z = x + 0.1 x³` (monotone, nonlinear).
pub const CHAIN_MEASUREMENT: [f64; 4] = [0.0, 1.0, 0.0, 0.1];

/// 1-D trajectory smoothing: `n` scalars `xᵢ` (truth `2 sin(0.01 i)`), a between factor on each
/// consecutive pair (σ = 0.05), a nonlinear [`Polynomial`] measurement `xᵢ + 0.1 xᵢ³` on each
/// (σ = 0.1) and a prior on `x₀`: `2n` factors. Initial values are all zero.
pub fn smoothing_chain(n: usize, seed: u64) -> Result<Problem<ScalarKey, f64>, GraphError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let truth: Vec<f64> = (0..n).map(|i| 2.0 * (0.01 * i as f64).sin()).collect();
    let mut values = Values::with_capacity(n);
    let keys: Vec<ScalarKey> = (0..n).map(|_| values.add_scalar(0.0)).collect();
    let mut graph = Graph::with_capacity(2 * n);
    if let (Some(&k0), Some(&t0)) = (keys.first(), truth.first()) {
        graph.add(PriorScalar::new(k0, t0, Noise::isotropic(1, 0.1)?)?);
    }
    let (between, meas) = (Noise::isotropic(1, 0.05)?, Noise::isotropic(1, 0.1)?);
    for i in 0..n {
        if i + 1 < n {
            let z = truth[i + 1] - truth[i] + 0.05 * gaussian(&mut rng);
            graph.add(BetweenScalar::new(keys[i], keys[i + 1], z, between.clone())?);
        }
        let x = truth[i];
        let z = x + 0.1 * x * x * x + 0.1 * gaussian(&mut rng);
        graph.add(Polynomial::new(keys[i], &CHAIN_MEASUREMENT, z, meas.clone())?);
    }
    Ok(Problem {
        graph,
        values,
        keys,
        truth,
    })
}

/// A pose-graph loop: `n ≥ 3` poses on a circle of radius 2 m in the xy plane (heading along
/// the circle), odometry between consecutive poses and a loop closure from the last back to
/// the first (σ = 0.01 rad, 0.02 m, noise in all six directions), and a tight prior on the
/// first. Initial values are dead reckoning with an extra drift of 0.8 rad heading and 0.8 m
/// sideways spread over the loop, so it starts far from closing.
pub fn pose_loop(n: usize, seed: u64) -> Result<Problem<PoseKey, Pose>, GraphError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let radius = 2.0;
    let truth: Vec<Pose> = (0..n)
        .map(|i| {
            let th = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
            let rot = Twist::new(0.0, 0.0, th, 0.0, 0.0, 0.0);
            Pose::new(
                se3_exp(&rot).rot,
                nalgebra::Vector3::new(radius * th.cos(), radius * th.sin(), 0.0),
            )
        })
        .collect();
    let sigmas = [0.01, 0.01, 0.01, 0.02, 0.02, 0.02];
    let noise = Noise::diagonal(&sigmas)?;
    let mut values = Values::with_capacity(n);
    let mut graph = Graph::with_capacity(n + 1);
    let mut keys = Vec::with_capacity(n);
    let mut guess = truth.first().copied().unwrap_or_default();
    let mut measurements = Vec::with_capacity(n);
    for i in 0..n {
        let j = (i + 1) % n;
        let exact = truth[i].inverse().compose(&truth[j]);
        let xi = Twist::from_fn(|k, _| sigmas[k] * gaussian(&mut rng));
        measurements.push(exact.compose(&se3_exp(&xi)));
    }
    let per_step = 0.8 / n.max(1) as f64;
    let drift = se3_exp(&Twist::new(0.0, 0.0, per_step, 0.0, per_step, 0.0));
    for z in &measurements {
        keys.push(values.add_pose(guess));
        guess = guess.compose(z).compose(&drift);
    }
    if let (Some(&k0), Some(&t0)) = (keys.first(), truth.first()) {
        graph.add(PriorPose::new(k0, t0, Noise::isotropic(6, 1e-3)?)?);
    }
    for (i, z) in measurements.into_iter().enumerate() {
        graph.add(BetweenPose::new(keys[i], keys[(i + 1) % n], z, noise.clone())?);
    }
    Ok(Problem {
        graph,
        values,
        keys,
        truth,
    })
}
