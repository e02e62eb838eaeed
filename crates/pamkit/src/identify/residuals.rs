//! The residuals of a parameter vector: every measured channel against the simulation of its
//! jump, sample by sample, each divided by the channel's noise level.

use super::parameter::{IdParameter, apply};
use super::signal::{SignalTerm, corrections};
use crate::compare::align::interpolate;
use crate::compare::{TimeSeries, matches_pattern};
use crate::model::RobotWorkspace;
use crate::sim::outputs::{Column, trajectory_table};
use crate::sim::{EndCondition, IntegratorChoice, PreparedJump, SimWorkspace, observe, simulate};

/// The channels fitted by default: every muscle's and the tank's pressure, every joint angle
/// and the torso's height, where a measured file has them.
pub const DEFAULT_CHANNELS: [&str; 3] = ["*_pressure_kPa", "*_angle_rad", "torso_z_m"];

/// The integrator tolerance of identification runs (tighter than a jump's default, so that
/// finite differences of the residuals are smooth).
const RTOL: f64 = 1e-8;

/// One measured jump: the job it fired (robot, start, tank, schedule) and its measurements,
/// on the schedule's clock (time zero = the schedule's time zero).
#[derive(Debug, Clone)]
pub struct Jump {
    /// A name for reports (e.g. its folder).
    pub name: String,
    /// The job: the model with its starting parameters and the fired schedule.
    pub job: PreparedJump,
    /// Measured series (a pressure log, kinematics, …) with `simulate`'s column names.
    pub measured: Vec<TimeSeries>,
    /// The filter the measured pressures passed through, if any (the controller's FIR): the
    /// simulated pressures pass through it too before they are compared.
    pub pressure_filter: Option<PressureFilter>,
}

/// A causal FIR on a sampled signal: output(t) = Σⱼ tapsⱼ · input(t − j · period).
#[derive(Debug, Clone, PartialEq)]
pub struct PressureFilter {
    /// The taps, newest input first.
    pub taps: Vec<f64>,
    /// The sampling period it ran at, s.
    pub period_s: f64,
}

impl PressureFilter {
    /// The filter's output at `t` for the signal `y` sampled at `time` (held at its first value
    /// before it, as a filter primed with its first input, and at its last after).
    pub fn at(&self, time: &[f64], y: &[f64], t: f64) -> f64 {
        let first = y.first().copied().unwrap_or(0.0);
        let last = y.last().copied().unwrap_or(0.0);
        self.taps
            .iter()
            .enumerate()
            .map(|(j, h)| {
                let tj = t - j as f64 * self.period_s;
                let v = match time.first() {
                    Some(&t0) if tj < t0 => first,
                    _ => interpolate(time, y, tj).unwrap_or(last),
                };
                h * v
            })
            .sum()
    }
}

/// A simulated trajectory table: named columns.
type Table = Vec<(String, Column)>;

/// One channel in the residual vector.
#[derive(Debug, Clone)]
pub(super) struct Channel {
    pub jump: String,
    pub column: String,
    pub samples: usize,
    /// Noise level, in the column's unit.
    pub sigma: f64,
    /// The spread of its measured values, in the column's unit.
    pub spread: f64,
    job: usize,
    filter: Option<PressureFilter>,
    times: Vec<f64>,
    values: Vec<f64>,
}

/// The jumps, their channels and a workspace per jump.
pub(super) struct Problem {
    params: Vec<IdParameter>,
    bases: Vec<PreparedJump>,
    jobs: Vec<PreparedJump>,
    channels: Vec<Channel>,
    workspaces: Vec<SimWorkspace>,
    simulations: usize,
    /// The correction terms every channel gets (after the model's parameters in `x`).
    terms: Vec<SignalTerm>,
    /// Per job, the model parameters it was last simulated with and its table, so that a
    /// change of a correction term alone runs no simulation.
    cache: Vec<Option<(Vec<f64>, Table)>>,
}

impl Problem {
    /// Set up: simulate every jump once with its own parameters to find the window where a
    /// measurement and its simulation overlap (up to the apex), and pick the channels.
    pub fn new(
        jumps: &[Jump],
        params: &[IdParameter],
        terms: &[SignalTerm],
        patterns: &[String],
    ) -> Result<Self, String> {
        if jumps.is_empty() {
            return Err("no measured jumps".into());
        }
        let mut bases = Vec::new();
        let mut channels = Vec::new();
        for (j, jump) in jumps.iter().enumerate() {
            let mut base = jump.job.clone();
            if let IntegratorChoice::Dopri5 { max_step, .. } = base.scenario.integrator {
                base.scenario.integrator = IntegratorChoice::Dopri5 { rtol: RTOL, max_step };
            }
            let table = simulated_table(&base, &mut SimWorkspace::new(&base.robot))
                .map_err(|e| format!("{}: {e}", jump.name))?;
            let apex = numbers(&table, "time_s")?
                .last()
                .copied()
                .ok_or_else(|| format!("{}: the simulation recorded no samples", jump.name))?;
            let names: Vec<String> = table.into_iter().map(|(n, _)| n).collect();
            // Past the apex the simulation is run on to the same time by the time limit, so
            // every parameter vector compares the same samples.
            base.scenario.end = EndCondition::TimeLimit;
            base.scenario.time_limit = apex;
            for series in &jump.measured {
                for col in &series.columns {
                    let wanted = patterns.iter().any(|p| matches_pattern(p, &col.name));
                    if !wanted || !names.contains(&col.name) {
                        continue;
                    }
                    let (times, values): (Vec<f64>, Vec<f64>) = series
                        .time
                        .iter()
                        .zip(&col.values)
                        .filter(|(t, v)| (0.0..=apex).contains(*t) && v.is_finite())
                        .map(|(&t, &v)| (t, v))
                        .unzip();
                    if times.len() < 2 {
                        continue;
                    }
                    let mean = values.iter().sum::<f64>() / values.len() as f64;
                    let spread = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64).sqrt();
                    channels.push(Channel {
                        jump: format!("{} ({})", jump.name, series.source_name),
                        column: col.name.clone(),
                        samples: times.len(),
                        sigma: spread.max(1e-12),
                        spread,
                        job: j,
                        filter: jump
                            .pressure_filter
                            .clone()
                            .filter(|_| col.name.ends_with("_pressure_kPa")),
                        times,
                        values,
                    });
                }
            }
            bases.push(base);
        }
        if channels.is_empty() {
            return Err(format!(
                "no measured column matches {} and the simulation between time zero and the apex",
                patterns.join(", ")
            ));
        }
        let total: usize = channels.iter().map(|c| c.samples).sum();
        let unknowns = params.len() + terms.len() * channels.len();
        if total <= unknowns {
            return Err(format!(
                "{total} measured samples cannot determine {unknowns} parameters"
            ));
        }
        Ok(Problem {
            cache: vec![None; bases.len()],
            params: params.to_vec(),
            jobs: bases.clone(),
            workspaces: bases.iter().map(|b| SimWorkspace::new(&b.robot)).collect(),
            bases,
            channels,
            simulations: 0,
            terms: terms.to_vec(),
        })
    }

    /// The correction terms' start, search interval and scale, channel after channel.
    pub fn signal_start(&self) -> Vec<(f64, (f64, f64), f64)> {
        self.channels
            .iter()
            .flat_map(|c| {
                self.terms
                    .iter()
                    .map(|t| (t.neutral(), t.bounds(c.spread), t.scale(c.spread)))
            })
            .collect()
    }

    /// The correction terms every channel gets.
    pub fn terms(&self) -> &[SignalTerm] {
        &self.terms
    }

    /// The parameters' values in the model as given.
    pub fn start_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.get(&self.bases[0])).collect()
    }

    /// The channels, in residual order.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Simulations run so far.
    pub fn simulations(&self) -> usize {
        self.simulations
    }

    /// Number of residuals.
    pub fn len(&self) -> usize {
        self.channels.iter().map(|c| c.samples).sum()
    }

    /// The normalised residuals (measured − corrected simulation) / σ at `x` (the model's
    /// parameters, then each channel's correction terms), channel after channel.
    pub fn residuals(&mut self, x: &[f64], out: &mut Vec<f64>) -> Result<(), String> {
        out.clear();
        let n = self.params.len();
        let (phys, signal) = x.split_at(n.min(x.len()));
        let nt = self.terms.len();
        for j in 0..self.jobs.len() {
            let fresh = !matches!(&self.cache[j], Some((p, _)) if p.as_slice() == phys);
            if fresh {
                apply(&self.bases[j], &mut self.jobs[j], &self.params, phys)?;
                self.simulations += 1;
                let table = simulated_table(&self.jobs[j], &mut self.workspaces[j])?;
                self.cache[j] = Some((phys.to_vec(), table));
            }
            let Some((_, table)) = &self.cache[j] else {
                return Err("internal: no simulation cached".into());
            };
            let time = numbers(table, "time_s")?;
            for (ci, c) in self.channels.iter().enumerate().filter(|(_, c)| c.job == j) {
                let (d, g, b) = corrections(&self.terms, signal.get(ci * nt..(ci + 1) * nt).unwrap_or(&[]));
                let sim = numbers(table, &c.column)?;
                let (first, last) = (sim.first().copied().unwrap_or(0.0), sim.last().copied().unwrap_or(0.0));
                for (&t, &v) in c.times.iter().zip(&c.values) {
                    let at = t - d;
                    let s = match &c.filter {
                        Some(f) => f.at(time, sim, at),
                        None if time.first().is_some_and(|&t0| at < t0) => first,
                        None => interpolate(time, sim, at).unwrap_or(last),
                    };
                    out.push((v - (g * s + b)) / c.sigma);
                }
            }
        }
        Ok(())
    }

    /// RMS of measured − simulated per channel at `x`, in each column's unit.
    pub fn channel_rms(&mut self, x: &[f64]) -> Result<Vec<f64>, String> {
        let mut r = Vec::new();
        self.residuals(x, &mut r)?;
        let mut at = 0;
        Ok(self
            .channels
            .iter()
            .map(|c| {
                let part = &r[at..at + c.samples];
                at += c.samples;
                c.sigma * (part.iter().map(|v| v * v).sum::<f64>() / c.samples as f64).sqrt()
            })
            .collect())
    }

    /// Weight every channel by its residual RMS at `x` (its noise, once the model fits).
    pub fn reweight(&mut self, x: &[f64]) -> Result<(), String> {
        let rms = self.channel_rms(x)?;
        for (c, r) in self.channels.iter_mut().zip(rms) {
            c.sigma = r.max(c.sigma * 1e-9).max(1e-15);
        }
        Ok(())
    }
}

/// Simulate `job` and build `simulate`'s trajectory table (its column names and units).
pub fn simulated_table(job: &PreparedJump, sw: &mut SimWorkspace) -> Result<Vec<(String, Column)>, String> {
    let res = simulate(job, sw, true).map_err(|e| format!("simulation failed: {e}"))?;
    let mut rw = RobotWorkspace::new(&job.robot);
    let obs = res
        .samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(trajectory_table(&job.robot, &obs))
}

/// The numeric column `name` of a trajectory table.
pub fn numbers<'a>(table: &'a [(String, Column)], name: &str) -> Result<&'a [f64], String> {
    match table.iter().find(|(n, _)| n == name) {
        Some((_, Column::Numbers(v))) => Ok(v),
        _ => Err(format!("the simulation has no numeric column {name}")),
    }
}
