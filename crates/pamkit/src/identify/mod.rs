//! System identification: fit model parameters to measured jumps (pressure logs, kinematics)
//! by bounded Levenberg–Marquardt over simulations, with confidence intervals from the
//! Jacobian (Σ = s²(JᵀJ)⁻¹) and the parameters the data cannot determine named, not guessed.
//! The thesis tuned tendon stiffness, tube diameter and damping by hand (§5.2) and names that
//! sensitivity as its main source of jump-height error (§5.3).

mod actuation_file;
mod covariance;
mod lm;
mod parameter;
mod residuals;
mod signal;

pub use actuation_file::fitted_actuation_toml;
pub use covariance::{CONDITION_WARNING, Uncertainty};
pub use parameter::{IdParameter, apply};
pub use residuals::{DEFAULT_CHANNELS, Jump, PressureFilter, numbers, simulated_table};
pub use signal::{SignalFit, SignalTerm};

use residuals::Problem;

/// What to fit and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The parameters, each with its search interval (SI; `None`: the default bounds).
    pub params: Vec<(IdParameter, Option<(f64, f64)>)>,
    /// Measured columns to fit, by name or `*` pattern (default [`DEFAULT_CHANNELS`]); only
    /// those the simulation also has are used.
    pub channels: Vec<String>,
    /// Correction terms fitted for every channel (`measured ≈ gain · model(t − delay) +
    /// bias`); none by default.
    pub signal_terms: Vec<SignalTerm>,
    /// Most Levenberg–Marquardt iterations per stage.
    pub max_iterations: usize,
}

impl Settings {
    /// `params` with default bounds and channels, 40 iterations.
    pub fn new(params: &[IdParameter]) -> Self {
        Settings {
            params: params.iter().map(|&p| (p, None)).collect(),
            channels: DEFAULT_CHANNELS.iter().map(|s| s.to_string()).collect(),
            signal_terms: Vec::new(),
            max_iterations: 40,
        }
    }
}

/// One parameter's result.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterFit {
    /// The parameter.
    pub parameter: IdParameter,
    /// Its value in the model before the fit (SI).
    pub start: f64,
    /// The search interval (SI).
    pub bounds: (f64, f64),
    /// The fitted value; `None` when the data cannot determine it.
    pub value: Option<f64>,
    /// Standard error (SI), when determined and not at a bound.
    pub std: Option<f64>,
    /// Whether the fit ended on a bound (its interval then does not apply).
    pub at_bound: bool,
}

impl ParameterFit {
    /// The 95 % confidence interval (±1.96 standard errors), when there is one.
    pub fn ci95(&self) -> Option<(f64, f64)> {
        let (v, s) = (self.value?, self.std?);
        Some((v - 1.96 * s, v + 1.96 * s))
    }
}

/// One measured channel's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelFit {
    /// The jump it belongs to.
    pub jump: String,
    /// The column, e.g. `knee_r_pressure_kPa`.
    pub column: String,
    /// Samples compared.
    pub samples: usize,
    /// RMS of measured − simulated before the fit, in the column's unit.
    pub rms_start: f64,
    /// The same after the fit.
    pub rms_fit: f64,
    /// The noise level the fit weighted it by (its residual RMS after the first stage), in the
    /// column's unit: the channel's normalised residuals are (measured − simulated) / this.
    pub sigma: f64,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Per parameter.
    pub parameters: Vec<ParameterFit>,
    /// Per measured channel.
    pub channels: Vec<ChannelFit>,
    /// Per channel and correction term, when any were fitted.
    pub signals: Vec<SignalFit>,
    /// Levenberg–Marquardt iterations, both stages.
    pub iterations: usize,
    /// Simulations run.
    pub simulations: usize,
    /// The condition number of JᵀJ in scaled parameters.
    pub condition: f64,
    /// Residual variance s² of the normalised residuals (≈ 1 when the noise model fits).
    pub residual_variance: f64,
    /// Parameters the data cannot determine.
    pub unidentifiable: Vec<IdParameter>,
    /// Things to know about the result.
    pub warnings: Vec<String>,
}

impl Fit {
    /// The fitted values, with the starting value where a parameter was not determined.
    pub fn values(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value.unwrap_or(p.start)).collect()
    }
}

/// Fit `settings.params` to `jumps` (each a job with the schedule it fired and its
/// measurements). Two stages: first every channel is weighted by its own spread, then by its
/// residual noise from the first stage (so a 1 kPa-noisy pressure and a 0.2°-noisy angle count
/// by their information), and the uncertainty comes from the second.
pub fn identify(jumps: &[Jump], settings: &Settings, progress: &mut dyn FnMut(usize, f64)) -> Result<Fit, String> {
    if settings.params.is_empty() {
        return Err("no parameters to fit".into());
    }
    let params: Vec<IdParameter> = settings.params.iter().map(|p| p.0).collect();
    for (k, p) in params.iter().enumerate() {
        if params[..k].contains(p) {
            return Err(format!("{} is listed twice", p.name()));
        }
    }
    for (k, t) in settings.signal_terms.iter().enumerate() {
        if settings.signal_terms[..k].contains(t) {
            return Err(format!("signal term {} is listed twice", t.name()));
        }
    }
    let mut problem = Problem::new(jumps, &params, &settings.signal_terms, &settings.channels)?;
    let start = problem.start_values();
    let bounds: Vec<(f64, f64)> = settings
        .params
        .iter()
        .zip(&start)
        .map(|(&(p, b), &x0)| b.unwrap_or_else(|| p.default_bounds(x0)))
        .collect();
    for ((p, &(lo, hi)), &x0) in params.iter().zip(&bounds).zip(&start) {
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) || !(lo..=hi).contains(&x0) {
            return Err(format!(
                "{}: bounds {lo} … {hi} {} must be increasing and hold the model's value {x0}",
                p.name(),
                p.unit()
            ));
        }
    }
    let mut scale: Vec<f64> = params.iter().zip(&start).map(|(p, &x0)| p.scale(x0)).collect();
    let n_phys = params.len();
    let mut start = start;
    let mut bounds = bounds;
    for (x0, b, sc) in problem.signal_start() {
        start.push(x0);
        bounds.push(b);
        scale.push(sc);
    }
    let rms_start = problem.channel_rms(&start)?;
    let mut iterations = 0;
    let mut x = start.clone();
    for stage in 0..2 {
        let run = lm::minimise(
            &mut problem,
            &x,
            &bounds,
            &scale,
            settings.max_iterations,
            &mut |it, cost| {
                progress(iterations + it, cost);
            },
        )?;
        iterations += run.iterations;
        x = run.x;
        if stage == 0 {
            problem.reweight(&x)?;
        }
    }
    let unc = covariance::uncertainty(&mut problem, &x, &scale)?;
    let rms_fit = problem.channel_rms(&x)?;
    let mut warnings = Vec::new();
    if unc.condition > CONDITION_WARNING {
        warnings.push(format!(
            "cond(JᵀJ) = {:.3e} exceeds {CONDITION_WARNING:.0e}: the data barely tell some parameters apart",
            unc.condition
        ));
    }
    let mut fits = Vec::new();
    for (k, &p) in params.iter().enumerate() {
        let (lo, hi) = bounds[k];
        let tol = 1e-6 * (hi - lo);
        let at_bound = x[k] - lo < tol || hi - x[k] < tol;
        let unidentifiable = unc.unidentifiable.contains(&k);
        if at_bound && !unidentifiable {
            warnings.push(format!(
                "{} ended on its bound {} {}: widen the bounds or check the data; no interval is given",
                p.name(),
                x[k],
                p.unit()
            ));
        }
        fits.push(ParameterFit {
            parameter: p,
            start: start[k],
            bounds: (lo, hi),
            value: (!unidentifiable).then_some(x[k]),
            std: (!unidentifiable && !at_bound).then(|| unc.std[k]).flatten(),
            at_bound,
        });
    }
    let terms = problem.terms().to_vec();
    let mut signals = Vec::new();
    for (ci, c) in problem.channels().iter().enumerate() {
        for (ti, &term) in terms.iter().enumerate() {
            let k = n_phys + ci * terms.len() + ti;
            let (lo, hi) = bounds[k];
            let tol = 1e-6 * (hi - lo);
            let at_bound = x[k] - lo < tol || hi - x[k] < tol;
            let unidentifiable = unc.unidentifiable.contains(&k);
            if unidentifiable {
                warnings.push(format!(
                    "the {} of {} is not identifiable from these data",
                    term.name(),
                    c.column
                ));
            } else if at_bound {
                warnings.push(format!(
                    "the {} of {} ended on its bound {}: no interval is given",
                    term.name(),
                    c.column,
                    x[k]
                ));
            }
            signals.push(SignalFit {
                jump: c.jump.clone(),
                column: c.column.clone(),
                term,
                bounds: (lo, hi),
                value: (!unidentifiable).then_some(x[k]),
                std: (!unidentifiable && !at_bound).then(|| unc.std[k]).flatten(),
                at_bound,
            });
        }
    }
    let unidentifiable: Vec<IdParameter> = unc
        .unidentifiable
        .iter()
        .filter(|&&k| k < n_phys)
        .map(|&k| params[k])
        .collect();
    if !unidentifiable.is_empty() {
        let names: Vec<&str> = unidentifiable.iter().map(|p| p.name()).collect();
        warnings.push(format!(
            "not identifiable from these data: {} (no value is given; the fitted model keeps the starting value)",
            names.join(", ")
        ));
    }
    let channels = problem
        .channels()
        .iter()
        .zip(rms_start.iter().zip(&rms_fit))
        .map(|(c, (&a, &b))| ChannelFit {
            jump: c.jump.clone(),
            column: c.column.clone(),
            samples: c.samples,
            rms_start: a,
            rms_fit: b,
            sigma: c.sigma,
        })
        .collect();
    Ok(Fit {
        parameters: fits,
        channels,
        signals,
        iterations,
        simulations: problem.simulations(),
        condition: unc.condition,
        residual_variance: unc.residual_variance,
        unidentifiable,
        warnings,
    })
}

#[cfg(test)]
mod tests;
