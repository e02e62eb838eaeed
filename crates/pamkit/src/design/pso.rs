//! Deterministic parallel particle swarm optimisation (minimisation) over a box of bounded
//! variables, searched in unit-cube coordinates (thesis ch. 6).
//!
//! Every random number a particle uses in iteration `k` comes from its own ChaCha8 stream
//! keyed by `(seed, k, particle index)`, and the global best is updated sequentially in
//! particle-index order, so a seed gives bit-identical results on any number of threads,
//! and a run resumed from a saved [`PsoState`] ends exactly where an uninterrupted run does.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// One bounded design variable; `log` searches uniformly in log10 space (e.g. a stiffness
/// from 1e3 to 1e6 N/m). Valid when `lo < hi`, both finite, and `lo > 0` if `log`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Lower end (real units).
    pub lo: f64,
    /// Upper end (real units).
    pub hi: f64,
    /// Search uniformly in log10 space rather than linearly.
    pub log: bool,
}

impl Bound {
    /// A bound searched uniformly between `lo` and `hi`.
    pub fn linear(lo: f64, hi: f64) -> Self {
        Self { lo, hi, log: false }
    }

    /// A bound searched uniformly in log10 space between `lo` and `hi` (both > 0).
    pub fn log(lo: f64, hi: f64) -> Self {
        Self { lo, hi, log: true }
    }

    /// Checks the bound, reporting it as variable `index` when it is invalid.
    pub fn validate(&self, index: usize) -> Result<(), PsoError> {
        let reason = if !self.lo.is_finite() || !self.hi.is_finite() {
            Some("both ends must be finite")
        } else if self.lo >= self.hi {
            Some("lo must be less than hi")
        } else if !(self.hi - self.lo).is_finite() {
            Some("the width hi - lo overflows")
        } else if self.log && self.lo <= 0.0 {
            Some("a log bound needs lo > 0")
        } else {
            None
        };
        match reason {
            None => Ok(()),
            Some(reason) => Err(PsoError::BadBound {
                index,
                lo: self.lo,
                hi: self.hi,
                log: self.log,
                reason,
            }),
        }
    }

    /// Maps a real value to unit coordinates (0 at `lo`, 1 at `hi`); not clamped, so values
    /// outside the bound map outside [0, 1] (and x ≤ 0 gives NaN for a log bound).
    pub fn to_unit(&self, x: f64) -> f64 {
        if self.log {
            let (l0, l1) = (self.lo.log10(), self.hi.log10());
            (x.log10() - l0) / (l1 - l0)
        } else {
            (x - self.lo) / (self.hi - self.lo)
        }
    }

    /// Maps unit coordinate `u` (clamped to [0, 1]) to a real value within the bound; the
    /// ends map exactly to `lo` and `hi`.
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u <= 0.0 {
            return self.lo;
        }
        if u >= 1.0 {
            return self.hi;
        }
        let x = if self.log {
            let (l0, l1) = (self.lo.log10(), self.hi.log10());
            10f64.powf(l0 + u * (l1 - l0))
        } else {
            self.lo + u * (self.hi - self.lo)
        };
        x.clamp(self.lo, self.hi)
    }
}

/// Why a swarm could not be started or resumed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PsoError {
    /// A variable's bound is unusable.
    #[error("bound of variable {index} is invalid (lo = {lo}, hi = {hi}, log = {log}): {reason}")]
    BadBound {
        /// Variable index.
        index: usize,
        /// Lower end as given.
        lo: f64,
        /// Upper end as given.
        hi: f64,
        /// Whether it was a log bound.
        log: bool,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// There are no variables to optimise.
    #[error("no design variables: the swarm needs at least one bound")]
    NoVariables,
    /// `particles` is zero.
    #[error("the swarm needs at least one particle")]
    ZeroParticles,
    /// `iterations` is zero.
    #[error("the swarm needs at least one iteration")]
    ZeroIterations,
    /// A coefficient of the velocity update is out of range.
    #[error("PSO setting `{name}` = {value} is invalid: {reason}")]
    BadSetting {
        /// Field of [`PsoSettings`].
        name: &'static str,
        /// Its value.
        value: f64,
        /// The accepted range.
        reason: &'static str,
    },
    /// A state to resume from does not fit the settings and bounds.
    #[error("cannot resume: state field `{field}` has length {found}, expected {expected}")]
    StateShape {
        /// Field of [`PsoState`].
        field: &'static str,
        /// Length the settings and bounds imply.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// A state to resume from holds a position outside the unit cube or a non-finite velocity.
    #[error("cannot resume: state field `{field}` of particle {particle} is outside its valid range")]
    StateValue {
        /// Field of [`PsoState`].
        field: &'static str,
        /// Particle index.
        particle: usize,
    },
}

/// Swarm size, length and coefficients; defaults are the thesis §6.2 values (5000 particles ×
/// 50 iterations, constriction coefficients w = 0.7298, c1 = c2 = 1.49618).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsoSettings {
    /// Number of particles (thesis §6.2: 5000).
    pub particles: usize,
    /// Number of iterations, each evaluating every particle once (thesis §6.2: 50).
    pub iterations: usize,
    /// Inertia weight w (thesis §6.2: 0.7298).
    pub inertia: f64,
    /// Attraction to the particle's own best, c1 (thesis §6.2: 1.49618).
    pub cognitive: f64,
    /// Attraction to the swarm's best, c2 (thesis §6.2: 1.49618).
    pub social: f64,
    /// Velocity limit per coordinate as a fraction of the unit cube, in (0, 1] (default 0.2).
    pub max_velocity: f64,
    /// Seed of every random number the swarm uses.
    pub seed: u64,
}

impl Default for PsoSettings {
    /// The thesis §6.2 swarm: 5000 particles × 50 iterations with constriction coefficients.
    fn default() -> Self {
        Self {
            particles: 5000,
            iterations: 50,
            inertia: 0.7298,
            cognitive: 1.49618,
            social: 1.49618,
            max_velocity: 0.2,
            seed: 0,
        }
    }
}

impl PsoSettings {
    /// Checks counts and coefficients: at least one particle and iteration, finite inertia,
    /// finite non-negative c1 and c2, and `max_velocity` in (0, 1].
    pub fn validate(&self) -> Result<(), PsoError> {
        if self.particles == 0 {
            return Err(PsoError::ZeroParticles);
        }
        if self.iterations == 0 {
            return Err(PsoError::ZeroIterations);
        }
        let bad = |name, value, reason| Err(PsoError::BadSetting { name, value, reason });
        if !self.inertia.is_finite() {
            return bad("inertia", self.inertia, "must be finite");
        }
        for (name, value) in [("cognitive", self.cognitive), ("social", self.social)] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(name, value, "must be finite and non-negative");
            }
        }
        if !(self.max_velocity > 0.0 && self.max_velocity <= 1.0) {
            return bad("max_velocity", self.max_velocity, "must lie in (0, 1]");
        }
        Ok(())
    }
}

/// Complete plain-data swarm state after an iteration: everything needed to resume
/// (positions and velocities in unit-cube coordinates, one row per particle).
#[derive(Debug, Clone, PartialEq)]
pub struct PsoState {
    /// Iterations completed; also keys the random streams of the next one.
    pub iteration: usize,
    /// Positions to evaluate next, in [0, 1] per coordinate.
    pub positions: Vec<Vec<f64>>,
    /// Velocities (unit-cube per iteration).
    pub velocities: Vec<Vec<f64>>,
    /// Each particle's best evaluated position.
    pub best_positions: Vec<Vec<f64>>,
    /// Each particle's best value (+∞ until it evaluates to something finite).
    pub best_values: Vec<f64>,
    /// The swarm's best position (the cube's centre until anything finite was found).
    pub global_best: Vec<f64>,
    /// The swarm's best value (+∞ until anything finite was found).
    pub global_best_value: f64,
    /// Objective evaluations so far.
    pub evaluations: usize,
}

/// Random-stream domain of the initial positions and velocities.
const STREAM_INIT: u64 = 0x494e_4954; // "INIT"
/// Random-stream domain of the velocity updates.
const STREAM_MOVE: u64 = 0x4d4f_5645; // "MOVE"

/// The random stream of one particle in one iteration: ChaCha8 keyed directly by
/// (seed, domain, iteration, particle), so distinct triples never share a stream.
fn particle_rng(seed: u64, domain: u64, iteration: usize, particle: usize) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[0..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&domain.to_le_bytes());
    key[16..24].copy_from_slice(&(iteration as u64).to_le_bytes());
    key[24..32].copy_from_slice(&(particle as u64).to_le_bytes());
    ChaCha8Rng::from_seed(key)
}

impl PsoState {
    /// Iteration 0: uniformly random positions in the unit cube and velocities within
    /// ±`max_velocity`, nothing evaluated yet (all values +∞).
    pub fn new(settings: &PsoSettings, dims: usize) -> Self {
        let n = settings.particles;
        let vmax = if settings.max_velocity.is_finite() {
            settings.max_velocity.abs()
        } else {
            0.0
        };
        let mut positions = Vec::with_capacity(n);
        let mut velocities = Vec::with_capacity(n);
        for i in 0..n {
            let mut rng = particle_rng(settings.seed, STREAM_INIT, 0, i);
            let x: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
            let v: Vec<f64> = (0..dims).map(|_| vmax * (2.0 * rng.random::<f64>() - 1.0)).collect();
            positions.push(x);
            velocities.push(v);
        }
        Self {
            iteration: 0,
            best_positions: positions.clone(),
            positions,
            velocities,
            best_values: vec![f64::INFINITY; n],
            global_best: vec![0.5; dims],
            global_best_value: f64::INFINITY,
            evaluations: 0,
        }
    }

    /// The swarm's best position in real units. Panics if `bounds` has a different length.
    pub fn best_design(&self, bounds: &[Bound]) -> Vec<f64> {
        assert_eq!(bounds.len(), self.global_best.len(), "one bound per design variable");
        self.global_best
            .iter()
            .zip(bounds)
            .map(|(&u, b)| b.from_unit(u))
            .collect()
    }

    /// Checks that this state fits `settings.particles` particles of `dims` coordinates.
    fn check_shape(&self, settings: &PsoSettings, dims: usize) -> Result<(), PsoError> {
        let n = settings.particles;
        let shape = |field, expected, found| {
            if expected == found {
                Ok(())
            } else {
                Err(PsoError::StateShape { field, expected, found })
            }
        };
        shape("positions", n, self.positions.len())?;
        shape("velocities", n, self.velocities.len())?;
        shape("best_positions", n, self.best_positions.len())?;
        shape("best_values", n, self.best_values.len())?;
        shape("global_best", dims, self.global_best.len())?;
        for i in 0..n {
            shape("positions", dims, self.positions[i].len())?;
            shape("velocities", dims, self.velocities[i].len())?;
            shape("best_positions", dims, self.best_positions[i].len())?;
            if !self.positions[i].iter().all(|u| (0.0..=1.0).contains(u)) {
                return Err(PsoError::StateValue {
                    field: "positions",
                    particle: i,
                });
            }
            if !self.velocities[i].iter().all(|v| v.is_finite()) {
                return Err(PsoError::StateValue {
                    field: "velocities",
                    particle: i,
                });
            }
        }
        Ok(())
    }
}

/// Checks every bound and that there is at least one.
fn validate_bounds(bounds: &[Bound]) -> Result<(), PsoError> {
    if bounds.is_empty() {
        return Err(PsoError::NoVariables);
    }
    bounds.iter().enumerate().try_for_each(|(i, b)| b.validate(i))
}

/// One iteration: evaluates the current positions in parallel, updates personal and global
/// bests, then moves the swarm.
///
/// `init` makes one scratch value per rayon worker job (e.g. a simulation workspace) so
/// evaluations don't allocate; `f(scratch, x_real)` is the objective to MINIMISE, given the
/// position in real units. NaN and other non-finite values count as +∞, so they never
/// become a best. Bests are updated sequentially in particle order with strict `<` (ties:
/// the lower index, and the earlier find, wins). Moving uses the standard update
/// `v = w v + c1 r1 (p - x) + c2 r2 (g - x)`, each coordinate clamped to ±`max_velocity`;
/// the cube's walls absorb: a coordinate leaving [0, 1] is clamped onto the wall and its
/// velocity zeroed, so optima on a bound are reachable exactly.
///
/// Panics if the state's shape does not match `settings.particles` and `bounds.len()`
/// ([`pso_run`] checks this and reports an error instead).
pub fn pso_iterate<W: Send, I: Fn() -> W + Sync, F: Fn(&mut W, &[f64]) -> f64 + Sync>(
    state: &mut PsoState,
    settings: &PsoSettings,
    bounds: &[Bound],
    init: &I,
    f: &F,
) {
    let dims = bounds.len();
    assert_eq!(
        state.global_best.len(),
        dims,
        "state and bounds disagree on the number of variables"
    );
    let n = state.positions.len();

    // Evaluate: one scratch value and one real-unit buffer per worker job.
    let values: Vec<f64> = state
        .positions
        .par_iter()
        .map_init(
            || (init(), vec![0.0; dims]),
            |(scratch, x), u| {
                for d in 0..dims {
                    x[d] = bounds[d].from_unit(u[d]);
                }
                let v = f(scratch, x);
                if v.is_finite() { v } else { f64::INFINITY }
            },
        )
        .collect();
    // Saturating: a resumed checkpoint's count is read from a file.
    state.evaluations = state.evaluations.saturating_add(n);

    // Personal and global bests, sequentially in particle order.
    for i in 0..n {
        if values[i] < state.best_values[i] {
            state.best_values[i] = values[i];
            state.best_positions[i].copy_from_slice(&state.positions[i]);
        }
        if state.best_values[i] < state.global_best_value {
            state.global_best_value = state.best_values[i];
            state.global_best.copy_from_slice(&state.best_positions[i]);
        }
    }

    // Move: every particle draws from its own stream for this iteration.
    let (w, c1, c2, vmax) = (
        settings.inertia,
        settings.cognitive,
        settings.social,
        settings.max_velocity,
    );
    let (seed, k) = (settings.seed, state.iteration);
    let g = &state.global_best;
    state
        .positions
        .par_iter_mut()
        .zip(state.velocities.par_iter_mut())
        .zip(state.best_positions.par_iter())
        .enumerate()
        .for_each(|(i, ((x, v), p))| {
            let mut rng = particle_rng(seed, STREAM_MOVE, k, i);
            for d in 0..dims {
                let r1: f64 = rng.random();
                let r2: f64 = rng.random();
                let mut vd = w * v[d] + c1 * r1 * (p[d] - x[d]) + c2 * r2 * (g[d] - x[d]);
                vd = vd.clamp(-vmax, vmax);
                let mut xd = x[d] + vd;
                if xd < 0.0 {
                    xd = 0.0;
                    vd = 0.0;
                } else if xd > 1.0 {
                    xd = 1.0;
                    vd = 0.0;
                }
                x[d] = xd;
                v[d] = vd;
            }
        });
    state.iteration += 1;
}

/// Runs the swarm until `settings.iterations` iterations are complete, from scratch or
/// resuming `start`; `on_iteration(&state)` runs after each iteration and returns false to
/// stop early (e.g. on Ctrl-C). Returns the final state; see [`pso_iterate`] for the
/// objective's contract.
pub fn pso_run<W: Send, I: Fn() -> W + Sync, F: Fn(&mut W, &[f64]) -> f64 + Sync>(
    settings: &PsoSettings,
    bounds: &[Bound],
    start: Option<PsoState>,
    init: &I,
    f: &F,
    mut on_iteration: impl FnMut(&PsoState) -> bool,
) -> Result<PsoState, PsoError> {
    settings.validate()?;
    validate_bounds(bounds)?;
    let mut state = match start {
        Some(state) => {
            state.check_shape(settings, bounds.len())?;
            state
        }
        None => PsoState::new(settings, bounds.len()),
    };
    while state.iteration < settings.iterations {
        pso_iterate(&mut state, settings, bounds, init, f);
        if !on_iteration(&state) {
            break;
        }
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn settings(particles: usize, iterations: usize, seed: u64) -> PsoSettings {
        PsoSettings {
            particles,
            iterations,
            seed,
            ..PsoSettings::default()
        }
    }

    fn run(s: &PsoSettings, bounds: &[Bound], f: impl Fn(&[f64]) -> f64 + Sync) -> PsoState {
        pso_run(s, bounds, None, &|| (), &|_: &mut (), x: &[f64]| f(x), |_| true).unwrap()
    }

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    }

    fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                .sum::<f64>()
    }

    #[test]
    fn defaults_are_thesis_values() {
        let s = PsoSettings::default();
        assert_eq!((s.particles, s.iterations), (5000, 50));
        assert_eq!(
            (s.inertia, s.cognitive, s.social, s.max_velocity),
            (0.7298, 1.49618, 1.49618, 0.2)
        );
        assert!(s.validate().is_ok());
    }

    #[test]
    fn sphere_converges() {
        let bounds = [Bound::linear(-5.0, 5.0); 3];
        let st = run(&settings(40, 150, 1), &bounds, sphere);
        assert!(st.global_best_value < 1e-6, "{}", st.global_best_value);
        assert_eq!(st.evaluations, 40 * 150);
        assert_eq!(st.iteration, 150);
        assert!((sphere(&st.best_design(&bounds)) - st.global_best_value).abs() < 1e-15);
    }

    #[test]
    fn rosenbrock_converges() {
        let bounds = [Bound::linear(-2.0, 2.0); 2];
        let st = run(&settings(100, 300, 2), &bounds, rosenbrock);
        let x = st.best_design(&bounds);
        assert!((x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 1e-3, "{x:?}");
    }

    #[test]
    fn rastrigin_finds_global_optimum() {
        let bounds = [Bound::linear(-5.12, 5.12); 2];
        let st = run(&settings(200, 200, 3), &bounds, rastrigin);
        assert!(st.global_best_value < 1e-3, "{}", st.global_best_value);
        let x = st.best_design(&bounds);
        assert!(x.iter().all(|v| v.abs() < 1e-2), "{x:?}");
    }

    #[test]
    fn optimum_on_a_wall_is_reached_exactly() {
        // Minimum at the upper end of a log bound and the lower end of a linear one.
        let bounds = [Bound::log(1e3, 1e6), Bound::linear(2.0, 3.0)];
        let st = run(&settings(30, 60, 4), &bounds, |x| -x[0].log10() + x[1]);
        assert_eq!(st.best_design(&bounds), vec![1e6, 2.0]);
    }

    #[test]
    fn same_result_on_one_and_two_threads() {
        let bounds = [
            Bound::linear(-5.12, 5.12),
            Bound::log(1e-2, 1e2),
            Bound::linear(0.0, 1.0),
        ];
        let s = settings(64, 25, 99);
        let f = |x: &[f64]| rastrigin(&[x[0], x[1].log10(), x[2] - 0.3]);
        let on = |n: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
            pool.install(|| run(&s, &bounds, f))
        };
        let (a, b) = (on(1), on(2));
        assert_eq!(a, b);
        assert!(a.global_best_value.is_finite());
        // A different seed gives a different swarm.
        let c = run(&PsoSettings { seed: 100, ..s }, &bounds, f);
        assert_ne!(a.positions, c.positions);
    }

    #[test]
    fn resume_matches_uninterrupted_run_and_early_stop() {
        let bounds = [Bound::linear(-2.0, 2.0); 2];
        let s = settings(30, 40, 5);
        let f = |_: &mut (), x: &[f64]| rosenbrock(x);
        let full = pso_run(&s, &bounds, None, &|| (), &f, |_| true).unwrap();

        let mut calls = 0;
        let mid = pso_run(&s, &bounds, None, &|| (), &f, |st| {
            calls += 1;
            st.iteration < 17
        })
        .unwrap();
        assert_eq!(mid.iteration, 17);
        assert_eq!(calls, 17);
        assert_eq!(mid.evaluations, 17 * 30);

        // Round-trip through a plain copy, as a saved file would.
        let saved = mid.clone();
        let resumed = pso_run(&s, &bounds, Some(saved), &|| (), &f, |_| true).unwrap();
        assert_eq!(resumed, full);

        // A finished state is returned unchanged.
        let again = pso_run(&s, &bounds, Some(full.clone()), &|| (), &f, |_| panic!("no iteration")).unwrap();
        assert_eq!(again, full);
    }

    #[test]
    fn init_runs_per_worker_job_not_per_particle() {
        let bounds = [Bound::linear(-1.0, 1.0); 2];
        let s = settings(256, 10, 6);
        let inits = AtomicUsize::new(0);
        let init = || {
            inits.fetch_add(1, Ordering::Relaxed);
            vec![0.0; 16]
        };
        let f = |w: &mut Vec<f64>, x: &[f64]| {
            w[0] = sphere(x);
            w[0]
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let st = pool
            .install(|| pso_run(&s, &bounds, None, &init, &f, |_| true))
            .unwrap();
        assert_eq!(st.evaluations, 2560);
        let n = inits.load(Ordering::Relaxed);
        assert!(n >= 10 && n < st.evaluations / 4, "init ran {n} times");
    }

    #[test]
    fn log_bound_round_trip() {
        let b = Bound::log(1e3, 1e6);
        assert_eq!(b.from_unit(0.0), 1e3);
        assert_eq!(b.from_unit(1.0), 1e6);
        assert_eq!(b.from_unit(-0.5), 1e3);
        assert_eq!(b.from_unit(1.5), 1e6);
        assert!((b.from_unit(0.5) / 10f64.powf(4.5) - 1.0).abs() < 1e-12);
        assert!((b.from_unit(1.0 / 3.0) / 1e4 - 1.0).abs() < 1e-12);
        for i in 0..=20 {
            let u = i as f64 / 20.0;
            assert!((b.to_unit(b.from_unit(u)) - u).abs() < 1e-12);
        }
        assert!((b.to_unit(31_622.776_601_683_792) - 0.5).abs() < 1e-12);
        let l = Bound::linear(-2.0, 6.0);
        assert_eq!(l.from_unit(0.25), 0.0);
        assert_eq!(l.to_unit(4.0), 0.75);
        assert_eq!((l.from_unit(0.0), l.from_unit(1.0)), (-2.0, 6.0));
    }

    #[test]
    fn log_bound_search_finds_stiffness() {
        let bounds = [Bound::log(1e3, 1e6)];
        let st = run(&settings(20, 60, 7), &bounds, |x| (x[0].log10() - 4.0).powi(2));
        assert!((st.best_design(&bounds)[0] / 1e4 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn nan_never_becomes_best() {
        let bounds = [Bound::linear(-1.0, 1.0); 2];
        let f = |x: &[f64]| if x[0] < 0.5 { f64::NAN } else { sphere(x) };
        let st = run(&settings(40, 30, 8), &bounds, f);
        assert!(st.global_best_value.is_finite());
        assert!(st.best_design(&bounds)[0] >= 0.5);
        assert!(st.best_values.iter().all(|v| !v.is_nan()));
        assert!((st.global_best_value - 0.25).abs() < 1e-3, "{}", st.global_best_value);

        // An objective that is never finite leaves the best at +∞ and the centre.
        let st = run(&settings(10, 3, 8), &bounds, |_| f64::NAN);
        assert_eq!(st.global_best_value, f64::INFINITY);
        assert_eq!(st.best_design(&bounds), vec![0.0, 0.0]);
        let st = run(&settings(10, 3, 8), &bounds, |_| f64::NEG_INFINITY);
        assert_eq!(st.global_best_value, f64::INFINITY);
    }

    #[test]
    fn ties_keep_the_lower_index() {
        let bounds = [Bound::linear(0.0, 1.0)];
        let st = run(&settings(10, 1, 9), &bounds, |_| 1.0);
        assert_eq!(st.global_best_value, 1.0);
        assert_eq!(st.global_best, st.best_positions[0]);
    }

    #[test]
    fn positions_stay_in_unit_cube() {
        let bounds = [Bound::linear(0.0, 1.0); 3];
        let s = PsoSettings {
            max_velocity: 1.0,
            inertia: 1.2,
            ..settings(30, 20, 10)
        };
        pso_run(&s, &bounds, None, &|| (), &|_: &mut (), x: &[f64]| -sphere(x), |st| {
            assert!(st.positions.iter().flatten().all(|u| (0.0..=1.0).contains(u)));
            assert!(st.velocities.iter().flatten().all(|v| v.abs() <= 1.0));
            true
        })
        .unwrap();
    }

    #[test]
    fn bad_bounds_are_errors() {
        let f = |_: &mut (), x: &[f64]| sphere(x);
        let s = settings(5, 2, 0);
        let go = |b: &[Bound]| pso_run(&s, b, None, &|| (), &f, |_| true).unwrap_err();
        let cases = [
            (Bound::linear(1.0, 1.0), "lo must be less than hi"),
            (Bound::linear(2.0, 1.0), "lo must be less than hi"),
            (Bound::linear(f64::NAN, 1.0), "both ends must be finite"),
            (Bound::linear(0.0, f64::INFINITY), "both ends must be finite"),
            (Bound::linear(-f64::MAX, f64::MAX), "the width hi - lo overflows"),
            (Bound::log(0.0, 1.0), "a log bound needs lo > 0"),
            (Bound::log(-1.0, 1.0), "a log bound needs lo > 0"),
        ];
        for (b, why) in cases {
            match go(&[Bound::linear(0.0, 1.0), b]) {
                PsoError::BadBound { index: 1, reason, .. } => assert_eq!(reason, why),
                e => panic!("{b:?}: unexpected {e}"),
            }
        }
        assert_eq!(go(&[]), PsoError::NoVariables);
        let msg = go(&[Bound::log(0.0, 1.0)]).to_string();
        assert!(
            msg.contains("variable 0") && msg.contains("log bound needs lo > 0"),
            "{msg}"
        );
    }

    #[test]
    fn bad_settings_and_states_are_errors() {
        let b = [Bound::linear(0.0, 1.0); 2];
        let f = |_: &mut (), x: &[f64]| sphere(x);
        let go = |s: &PsoSettings, st: Option<PsoState>| pso_run(s, &b, st, &|| (), &f, |_| true).unwrap_err();
        let s = settings(5, 2, 0);
        assert_eq!(go(&settings(0, 2, 0), None), PsoError::ZeroParticles);
        assert_eq!(go(&settings(5, 0, 0), None), PsoError::ZeroIterations);
        assert!(matches!(
            go(&PsoSettings { max_velocity: 0.0, ..s }, None),
            PsoError::BadSetting { .. }
        ));
        assert!(matches!(
            go(&PsoSettings { inertia: f64::NAN, ..s }, None),
            PsoError::BadSetting { .. }
        ));
        assert!(matches!(
            go(&PsoSettings { social: -1.0, ..s }, None),
            PsoError::BadSetting { .. }
        ));

        let wrong_dims = PsoState::new(&s, 3);
        assert!(matches!(
            go(&s, Some(wrong_dims)),
            PsoError::StateShape {
                field: "global_best",
                ..
            }
        ));
        let wrong_count = PsoState::new(&settings(6, 2, 0), 2);
        let e = go(&s, Some(wrong_count));
        assert_eq!(
            e,
            PsoError::StateShape {
                field: "positions",
                expected: 5,
                found: 6
            }
        );
        let mut outside = PsoState::new(&s, 2);
        outside.positions[3][1] = 1.5;
        assert_eq!(
            go(&s, Some(outside)),
            PsoError::StateValue {
                field: "positions",
                particle: 3
            }
        );
    }

    #[test]
    fn new_state_is_reproducible_and_unevaluated() {
        let s = settings(50, 1, 11);
        let a = PsoState::new(&s, 4);
        assert_eq!(a, PsoState::new(&s, 4));
        assert_eq!(a.iteration, 0);
        assert_eq!(a.evaluations, 0);
        assert!(a.best_values.iter().all(|v| *v == f64::INFINITY));
        assert!(a.positions.iter().flatten().all(|u| (0.0..1.0).contains(u)));
        assert!(a.velocities.iter().flatten().all(|v| v.abs() <= s.max_velocity));
        assert_ne!(a.positions[0], a.positions[1]);
    }
}
