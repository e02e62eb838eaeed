//! The emulator's plant: the pressures a controller's sensors would read, from simulating the
//! fired schedule with the pamkit simulator, plus transducer noise and ADC quantisation.

use pamkit::pneumatics::{ValveEvent, ValveSchedule};
use pamkit::sim::outputs::{Column, trajectory_table};
use pamkit::sim::{PreparedJump, SimWorkspace, simulate};
use pamkit_outputs::observations;
use pamkit_wire::{Event, SensorScale};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::channels::{ChannelMap, valve_action};

/// The sensors' model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// Standard deviation of each reading's Gaussian noise, Pa.
    pub noise_pa: f64,
    /// Transducer full scale, gauge Pa (a 0.5–4.5 V transducer: the ADC's 0–5 V span reads
    /// −⅛ … 9⁄8 of it, where readings clamp).
    pub full_scale_pa: f64,
    /// ADC resolution, bits (thesis §3.1.2: 14).
    pub bits: u32,
    /// Seed of the noise.
    pub seed: u64,
    /// Time constant of a muscle's pressure after its valve vents, s (an emulator
    /// approximation: the simulator's run ends at the apex).
    pub vent_tau_s: f64,
}

impl Default for SensorModel {
    /// 1 kPa of noise on a 0–100 psi transducer behind a 14-bit ADC, seed 0, 50 ms vents.
    fn default() -> Self {
        SensorModel {
            noise_pa: 1000.0,
            full_scale_pa: pamkit::units::psi_to_pa(100.0),
            bits: 14,
            seed: 0,
            vent_tau_s: 0.05,
        }
    }
}

/// A simulated run: time (s after time zero) and gauge pressure per sensor (Pa).
struct Trajectory {
    t0_us: u64,
    time: Vec<f64>,
    pressures: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Sensor `s` at `t` s after time zero, linear between samples, held outside them.
    fn at(&self, s: usize, t: f64) -> f64 {
        let (time, p) = (&self.time, &self.pressures[s]);
        let k = time.partition_point(|&x| x <= t);
        if k == 0 {
            return p[0];
        }
        if k == time.len() {
            return p[k - 1];
        }
        let w = (t - time[k - 1]) / (time[k] - time[k - 1]);
        p[k - 1] + w * (p[k] - p[k - 1])
    }
}

/// The plant: what each sensor reads at a given MCU time.
pub struct Plant {
    job: PreparedJump,
    map: ChannelMap,
    sensors: SensorModel,
    rng: ChaCha8Rng,
    idle: Vec<f64>,
    run: Option<Trajectory>,
    vented: Vec<Option<(u64, f64)>>,
}

impl Plant {
    /// A plant for `job` (the robot, start pose, tank and friction; its valve schedule is only
    /// used for the pressures before anything fires).
    pub fn new(job: PreparedJump, sensors: SensorModel) -> Result<Self, String> {
        let map = ChannelMap::of(&job.robot);
        let n = map.joints.len();
        let first = simulate_pressures(&job, &map)?;
        let idle = (0..=n).map(|s| first.pressures[s][0]).collect();
        Ok(Plant {
            rng: ChaCha8Rng::seed_from_u64(sensors.seed),
            job,
            map,
            sensors,
            idle,
            run: None,
            vented: vec![None; n],
        })
    }

    /// The channel map (the robot's actuators).
    pub fn channels(&self) -> &ChannelMap {
        &self.map
    }

    /// The schedule `events` fired with time zero at MCU time `t0_us`: simulate it. The noise
    /// starts again from its seed, so a run's log depends only on the schedule and the seed.
    pub fn fire(&mut self, t0_us: u64, events: &[Event]) -> Result<(), String> {
        let mut job = self.job.clone();
        for (c, a) in job.robot.actuation.actuators.iter_mut().enumerate() {
            let evs: Vec<ValveEvent> = events
                .iter()
                .filter(|e| usize::from(e.channel) == c)
                .map(|e| ValveEvent {
                    time: f64::from(e.t_us) * 1e-6,
                    action: valve_action(e.state),
                })
                .collect();
            a.valve = ValveSchedule::new(evs).map_err(|e| format!("valve {}: {e}", a.name))?;
        }
        let mut run = simulate_pressures(&job, &self.map)?;
        run.t0_us = t0_us;
        self.run = Some(run);
        self.vented.iter_mut().for_each(|v| *v = None);
        self.rng = ChaCha8Rng::seed_from_u64(self.sensors.seed);
        Ok(())
    }

    /// Channel `channel`'s valve vented at `now_us`: its muscle empties from then on.
    pub fn vent(&mut self, channel: usize, now_us: u64) {
        if self.run.is_some() && channel < self.vented.len() && self.vented[channel].is_none() {
            let p = self.true_pressure(channel, now_us);
            self.vented[channel] = Some((now_us, p));
        }
    }

    /// The true gauge pressure of sensor `s` at `now_us`, Pa.
    pub fn true_pressure(&self, s: usize, now_us: u64) -> f64 {
        if let Some(Some((tv, pv))) = self.vented.get(s) {
            let dt = now_us.saturating_sub(*tv) as f64 * 1e-6;
            return pv * (-dt / self.sensors.vent_tau_s).exp();
        }
        match &self.run {
            Some(run) => run.at(s, (now_us as f64 - run.t0_us as f64) * 1e-6),
            None => self.idle.get(s).copied().unwrap_or(0.0),
        }
    }

    /// What sensor `s` reads at `now_us`: the true pressure plus noise, clamped to the ADC's
    /// span and quantised to its resolution over that span, gauge Pa.
    pub fn read(&mut self, s: usize, now_us: u64) -> i32 {
        let noise = self.sensors.noise_pa * standard_normal(&mut self.rng);
        let fs = self.sensors.full_scale_pa;
        let (lo, hi) = (-fs / 8.0, fs * 9.0 / 8.0);
        let p = (self.true_pressure(s, now_us) + noise).clamp(lo, hi);
        let lsb = (hi - lo) / f64::from((1u32 << self.sensors.bits.clamp(1, 24)) - 1);
        (lo + ((p - lo) / lsb).round() * lsb).round() as i32
    }

    /// How the controller reports these transducers on the wire (14-bit codes over the same
    /// −⅛ … 9⁄8 span).
    pub fn scale(&self) -> SensorScale {
        SensorScale::transducer(self.sensors.full_scale_pa.round() as i32)
    }

    /// One step of the ADC, Pa.
    pub fn resolution_pa(&self) -> f64 {
        1.25 * self.sensors.full_scale_pa / f64::from((1u32 << self.sensors.bits.clamp(1, 24)) - 1)
    }
}

/// One standard normal draw (Box–Muller).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Simulate `job` and keep each sensor's gauge pressure (Pa) against time.
fn simulate_pressures(job: &PreparedJump, map: &ChannelMap) -> Result<Trajectory, String> {
    let mut sw = SimWorkspace::new(&job.robot);
    let res = simulate(job, &mut sw, true).map_err(|e| format!("the emulator's plant: {e}"))?;
    let obs = observations(job, &res)?;
    let table = trajectory_table(&job.robot, &obs);
    let column = |name: &str| -> Result<Vec<f64>, String> {
        match table.iter().find(|(n, _)| n == name) {
            Some((_, Column::Numbers(v))) => Ok(v.clone()),
            _ => Err(format!("the emulator's plant: no numeric trajectory column {name}")),
        }
    };
    let time = column("time_s")?;
    if time.is_empty() {
        return Err("the emulator's plant: the simulation recorded no samples".into());
    }
    let pressures = map
        .pressure_columns()
        .iter()
        .map(|c| column(c).map(|v| v.into_iter().map(|kpa| kpa * 1e3).collect()))
        .collect::<Result<_, _>>()?;
    Ok(Trajectory {
        t0_us: 0,
        time,
        pressures,
    })
}
