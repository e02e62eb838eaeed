//! Identification against synthetic jumps made with known parameters.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::compare::{Column as SeriesColumn, TimeSeries};
use crate::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use crate::model::{Robot, RobotWorkspace};
use crate::sim::outputs::{Column, trajectory_table};
use crate::sim::{IntegratorChoice, PreparedJump, Scenario, SimWorkspace, observe, prepare, simulate};

/// One standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn nominal() -> PreparedJump {
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
}

/// The jump as the measurement saw it: exact physics, so the simulation runs at the tolerance
/// identification uses (a looser one would leave integrator error for the fit to explain).
fn exact(mut job: PreparedJump) -> PreparedJump {
    if let IntegratorChoice::Dopri5 { max_step, .. } = job.scenario.integrator {
        job.scenario.integrator = IntegratorChoice::Dopri5 { rtol: 1e-8, max_step };
    }
    job
}

/// The "measured" jump: `truth` simulated, its pressures (1 kPa noise), joint angles
/// (0.003 rad ≈ 0.17°) and torso height (1 mm), every 1 ms, as a pressure log and kinematics.
fn measured(base: &PreparedJump, params: &[IdParameter], truth: &[f64], seed: u64) -> Vec<TimeSeries> {
    measured_through(base, params, truth, seed, None)
}

/// [`measured`], the pressures passed through `filter` before the noise.
fn measured_through(
    base: &PreparedJump,
    params: &[IdParameter],
    truth: &[f64],
    seed: u64,
    filter: Option<&PressureFilter>,
) -> Vec<TimeSeries> {
    let base = exact(base.clone());
    let mut job = base.clone();
    apply(&base, &mut job, params, truth).unwrap();
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
    let mut rw = RobotWorkspace::new(&job.robot);
    let obs: Vec<_> = res
        .samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).unwrap())
        .collect();
    let table = trajectory_table(&job.robot, &obs);
    let col = |name: &str| match table.iter().find(|(n, _)| n == name) {
        Some((_, Column::Numbers(v))) => v.clone(),
        _ => panic!("{name}"),
    };
    let time = col("time_s");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut noisy = |name: &str, sigma: f64| {
        let clean = col(name);
        let seen: Vec<f64> = match filter.filter(|_| name.ends_with("_kPa")) {
            Some(f) => time.iter().map(|&t| f.at(&time, &clean, t)).collect(),
            None => clean,
        };
        SeriesColumn {
            name: name.into(),
            values: seen.iter().map(|v| v + sigma * normal(&mut rng)).collect(),
        }
    };
    let joints = ["knee_r", "hip_r", "hip_l", "knee_l"];
    let mut pressures: Vec<SeriesColumn> = joints
        .iter()
        .map(|j| noisy(&format!("{j}_pressure_kPa"), 1.0))
        .collect();
    pressures.push(noisy("tank_pressure_kPa", 1.0));
    let mut kinematics: Vec<SeriesColumn> = joints.iter().map(|j| noisy(&format!("{j}_angle_rad"), 0.003)).collect();
    kinematics.push(noisy("torso_z_m", 0.001));
    vec![
        TimeSeries::new("pressure_log.csv", time.clone(), pressures).unwrap(),
        TimeSeries::new("kinematics.csv", time, kinematics).unwrap(),
    ]
}

#[test]
fn tendon_stiffness_tube_diameter_and_damping_are_recovered_within_3_percent_inside_their_intervals() {
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let base = nominal();
    let start: Vec<f64> = params.iter().map(|p| p.get(&base)).collect();
    let truth = [start[0] * 1.25, start[1] * 0.92, start[2] * 1.6];
    // Sixteen noise draws: every fit within 3 %, and the 95 % intervals covering the truth as
    // often as 95 % intervals should (at least 42 of 48; the binomial 1 % tail).
    let (mut covered, mut intervals) = (0, 0);
    for seed in 0..16 {
        let jumps = [Jump {
            name: "synthetic".into(),
            measured: measured(&base, &params, &truth, seed),
            pressure_filter: None,
            job: base.clone(),
        }];
        let fit = identify(&jumps, &Settings::new(&params), &mut |_, _| {}).unwrap();
        assert!(
            fit.unidentifiable.is_empty() && fit.warnings.is_empty(),
            "{:?}",
            fit.warnings
        );
        for (p, &t) in fit.parameters.iter().zip(&truth) {
            let v = p.value.unwrap();
            assert!(
                (v / t - 1.0).abs() < 0.03,
                "seed {seed}: {}: fitted {v}, truth {t}",
                p.parameter.name()
            );
            let (lo, hi) = p.ci95().unwrap();
            intervals += 1;
            covered += usize::from(lo <= t && t <= hi);
        }
        if seed > 0 {
            continue;
        }
        // The second stage weights each channel by its noise: the pressures' residual RMS is
        // the injected 1 kPa, the angles' 0.003 rad, the torso's 1 mm, within 10 %.
        for c in &fit.channels {
            let noise = if c.column.ends_with("_kPa") {
                1.0
            } else if c.column.ends_with("_rad") {
                0.003
            } else {
                0.001
            };
            assert!(
                (c.rms_fit / noise - 1.0).abs() < 0.1,
                "{}: RMS {} against {noise}",
                c.column,
                c.rms_fit
            );
            assert!(c.rms_start > 3.0 * c.rms_fit, "{}", c.column);
        }
        assert!(
            (fit.residual_variance - 1.0).abs() < 0.1,
            "s² = {}",
            fit.residual_variance
        );
    }
    assert!(covered >= 42, "{covered} of {intervals} intervals cover the truth");
}

#[test]
fn a_parameter_the_jump_never_feels_is_named_unidentifiable() {
    // Springs that engage only far past the straight pose (knees at −170°, hips at +170°)
    // never push during a jump, so their stiffness leaves no trace in the data.
    let params = [IdParameter::TendonStiffness, IdParameter::SpringScale];
    let mut base = nominal();
    for a in &mut base.robot.actuation.actuators {
        let sign = if a.name.starts_with("knee") { -1.0 } else { 1.0 };
        a.loads.spring_engage_angle = sign * 170f64.to_radians();
    }
    let truth = [params[0].get(&base) * 1.1, 1.0];
    let jumps = [Jump {
        name: "synthetic".into(),
        measured: measured(&base, &params, &truth, 2),
        pressure_filter: None,
        job: base,
    }];
    let fit = identify(&jumps, &Settings::new(&params), &mut |_, _| {}).unwrap();
    assert_eq!(fit.unidentifiable, [IdParameter::SpringScale], "{:?}", fit.warnings);
    assert_eq!(fit.parameters[1].value, None);
    assert!(
        fit.warnings.iter().any(|w| w.contains("spring_stiffness")),
        "{:?}",
        fit.warnings
    );
    let v = fit.parameters[0].value.unwrap();
    assert!((v / truth[0] - 1.0).abs() < 0.03, "tendon {v} against {}", truth[0]);
}

#[test]
fn bad_settings_are_refused_with_the_reason() {
    let jumps = [Jump {
        name: "synthetic".into(),
        job: nominal(),
        measured: measured(&nominal(), &[IdParameter::Damping], &[0.03], 3),
        pressure_filter: None,
    }];
    let twice = Settings::new(&[IdParameter::Damping, IdParameter::Damping]);
    assert!(identify(&jumps, &twice, &mut |_, _| {}).unwrap_err().contains("twice"));
    let mut outside = Settings::new(&[IdParameter::Damping]);
    outside.params[0].1 = Some((0.05, 0.1));
    assert!(
        identify(&jumps, &outside, &mut |_, _| {})
            .unwrap_err()
            .contains("hold the model's value")
    );
    let mut none = Settings::new(&[IdParameter::Damping]);
    none.channels = vec!["nothing_*".into()];
    assert!(
        identify(&jumps, &none, &mut |_, _| {})
            .unwrap_err()
            .contains("no measured column")
    );
}

#[test]
fn the_fitted_actuation_file_loads_with_the_fitted_values() {
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
        IdParameter::SpringScale,
    ];
    let base = nominal();
    let mut fitted = base.clone();
    let values = [9_876.5, 0.0038, 0.0456, 1.5];
    apply(&base, &mut fitted, &params, &values).unwrap();
    let text = fitted_actuation_toml(
        JUMPING_ROBOT_ACTUATION,
        "built in",
        &params,
        &values,
        &fitted,
        "fitted by a test",
    )
    .unwrap();
    assert!(text.starts_with("# fitted by a test\n"));
    let back = parse_actuation(&text, "fitted.toml").unwrap();
    for (a, f) in back.actuators.iter().zip(&fitted.robot.actuation.actuators) {
        assert_eq!(a.joint, f.joint);
        assert!((a.tendon_stiffness / 9_876.5 - 1.0).abs() < 1e-6);
        assert!((a.tube.diameter / 0.0038 - 1.0).abs() < 1e-6);
        assert!((a.loads.damping / 0.0456 - 1.0).abs() < 1e-6);
        assert!((a.loads.spring_stiffness / f.loads.spring_stiffness - 1.0).abs() < 1e-6);
        assert!(f.loads.spring_stiffness > 0.0);
    }
}

#[test]
fn a_fitted_biarticular_file_keeps_each_joints_damping_and_springs_once() {
    use crate::description::actuation::JUMPING_BIARTICULAR_ACTUATION;
    let robot = Robot::jumping_biarticular().unwrap();
    let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let base = prepare(&robot, &Scenario::default_jump(&names)).unwrap();
    let params = [IdParameter::Damping, IdParameter::SpringScale];
    let values = [0.05, 1.5];
    let mut fitted = base.clone();
    apply(&base, &mut fitted, &params, &values).unwrap();
    let acts = &fitted.robot.actuation.actuators;
    // The fitted damping sits once per joint: on the mono-articular muscles, not on bi_r/bi_l.
    assert!(acts[..4].iter().all(|a| a.loads.damping == 0.05));
    assert!(
        acts[4..]
            .iter()
            .all(|a| a.loads.damping == 0.0 && a.loads.spring_stiffness == 0.0)
    );
    let text = fitted_actuation_toml(JUMPING_BIARTICULAR_ACTUATION, "bi", &params, &values, &fitted, "test").unwrap();
    let back = parse_actuation(&text, "fitted.toml").unwrap();
    for (a, f) in back.actuators.iter().zip(acts) {
        assert_eq!(a.name, f.name);
        assert!(
            (a.loads.damping - f.loads.damping).abs() < 1e-9,
            "{}: {}",
            a.name,
            a.loads.damping
        );
        assert!(
            (a.loads.spring_stiffness - f.loads.spring_stiffness).abs() < 1e-9,
            "{}",
            a.name
        );
    }
    assert!(
        back.actuators[1].loads.spring_stiffness > 3.0,
        "the hip spring, scaled 1.5×"
    );
}

#[test]
fn two_jumps_with_different_schedules_are_fitted_together() {
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let long = nominal();
    let mut short = long.clone();
    let window = crate::pneumatics::ValveSchedule::window(0.0, 0.09).unwrap();
    short.scenario.valves.iter_mut().for_each(|(_, s)| *s = window.clone());
    let short = prepare(&short.robot, &short.scenario).unwrap();
    let start: Vec<f64> = params.iter().map(|p| p.get(&long)).collect();
    let truth = [start[0] * 0.8, start[1] * 1.05, start[2] * 0.7];
    let jumps: Vec<Jump> = [(&long, 11), (&short, 12)]
        .into_iter()
        .map(|(job, seed)| Jump {
            name: format!("seed {seed}"),
            measured: measured(job, &params, &truth, seed),
            pressure_filter: None,
            job: job.clone(),
        })
        .collect();
    let fit = identify(&jumps, &Settings::new(&params), &mut |_, _| {}).unwrap();
    assert_eq!(fit.channels.len(), 20, "ten channels from each jump");
    assert!(fit.channels.iter().any(|c| c.jump.starts_with("seed 12")));
    for (p, &t) in fit.parameters.iter().zip(&truth) {
        let v = p.value.unwrap();
        assert!(
            (v / t - 1.0).abs() < 0.03,
            "{}: fitted {v}, truth {t}",
            p.parameter.name()
        );
    }
}

#[test]
fn the_pressure_filter_is_the_causal_fir_it_says() {
    // A ten-tap moving average of a ramp y = t (held before t = 0): t − 4.5 T once all ten
    // inputs are past zero, and the mean of the held zeros and the ramp before.
    let f = PressureFilter {
        taps: vec![0.1; 10],
        period_s: 0.01,
    };
    let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.001).collect();
    let y = time.clone();
    assert!((f.at(&time, &y, 0.095) - (0.095 - 0.045)).abs() < 1e-12);
    let early: f64 = (0..10).map(|j| (0.02 - j as f64 * 0.01_f64).max(0.0)).sum::<f64>() / 10.0;
    assert!((f.at(&time, &y, 0.02) - early).abs() < 1e-12);
    assert!(
        (f.at(&time, &y, 0.5) - 0.1).abs() < 1e-12,
        "held at the last value after the series"
    );
}

#[test]
fn a_filtered_pressure_log_is_fitted_through_its_filter_and_biased_without_it() {
    // The controller's filter delays and smooths the pressures: a 20-tap moving average at
    // 1 kHz here (10 ms of delay).
    let filter = PressureFilter {
        taps: vec![0.05; 20],
        period_s: 0.001,
    };
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let base = nominal();
    let start: Vec<f64> = params.iter().map(|p| p.get(&base)).collect();
    let truth = [start[0] * 1.25, start[1] * 0.92, start[2] * 1.6];
    let data = measured_through(&base, &params, &truth, 21, Some(&filter));
    let fit_with = |f: Option<PressureFilter>| {
        let jumps = [Jump {
            name: "filtered".into(),
            job: base.clone(),
            measured: data.clone(),
            pressure_filter: f,
        }];
        identify(&jumps, &Settings::new(&params), &mut |_, _| {}).unwrap()
    };
    let with = fit_with(Some(filter.clone()));
    for (p, &t) in with.parameters.iter().zip(&truth) {
        let v = p.value.unwrap();
        assert!(
            (v / t - 1.0).abs() < 0.03,
            "{}: fitted {v}, truth {t}",
            p.parameter.name()
        );
    }
    // Without the filter in the model the same data pull the fit off: some interval misses.
    let without = fit_with(None);
    let missed = without
        .parameters
        .iter()
        .zip(&truth)
        .any(|(p, &t)| p.ci95().is_none_or(|(lo, hi)| t < lo || t > hi));
    assert!(missed, "{:?}", without.parameters);
}

#[test]
fn a_sensor_gain_and_bias_and_a_video_clock_delay_are_fitted_per_signal_and_the_model_stays_right() {
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let base = nominal();
    let start: Vec<f64> = params.iter().map(|p| p.get(&base)).collect();
    let truth = [start[0] * 1.25, start[1] * 0.92, start[2] * 1.6];
    let mut series = measured(&base, &params, &truth, 3);
    // The knee_r pressure sensor reads 5 % high and 3 kPa above; the video's clock runs 4 ms
    // late (every kinematic channel shows the motion 4 ms after it happened).
    for s in &mut series {
        if let Some(c) = s.columns.iter_mut().find(|c| c.name == "knee_r_pressure_kPa") {
            c.values.iter_mut().for_each(|v| *v = 1.05 * *v + 3.0);
        }
        if s.source_name == "kinematics.csv" {
            s.time.iter_mut().for_each(|t| *t += 0.004);
        }
    }
    let jumps = [Jump {
        name: "synthetic".into(),
        measured: series,
        pressure_filter: None,
        job: base.clone(),
    }];
    let plain = identify(&jumps, &Settings::new(&params), &mut |_, _| {}).unwrap();
    let mut settings = Settings::new(&params);
    settings.signal_terms = vec![SignalTerm::Delay, SignalTerm::Gain, SignalTerm::Bias];
    let fit = identify(&jumps, &settings, &mut |_, _| {}).unwrap();
    let worst = |f: &Fit| {
        f.parameters
            .iter()
            .zip(&truth)
            .map(|(p, t)| (p.value.unwrap_or(p.start) / t - 1.0).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(&fit) < 0.03, "{:?}", fit.parameters);
    assert!(
        worst(&plain) > 2.0 * worst(&fit),
        "plain {} vs corrected {}",
        worst(&plain),
        worst(&fit)
    );
    let term = |column: &str, term: SignalTerm| {
        fit.signals
            .iter()
            .find(|s| s.column == column && s.term == term)
            .and_then(|s| s.value)
            .unwrap_or(f64::NAN)
    };
    assert!(
        (term("knee_r_pressure_kPa", SignalTerm::Gain) - 1.05).abs() < 0.01,
        "{:?}",
        fit.signals
    );
    assert!(
        (term("knee_r_pressure_kPa", SignalTerm::Bias) - 3.0).abs() < 1.0,
        "{:?}",
        fit.signals
    );
    assert!((term("hip_l_pressure_kPa", SignalTerm::Gain) - 1.0).abs() < 0.01);
    for j in ["knee_r", "hip_r", "hip_l", "knee_l"] {
        let d = term(&format!("{j}_angle_rad"), SignalTerm::Delay);
        assert!((d - 0.004).abs() < 0.001, "{j}: delay {d} s");
    }
    // A correction changed alone runs no simulation: about two per iteration and parameter.
    assert!(
        fit.simulations < plain.simulations * 4,
        "{} vs {}",
        fit.simulations,
        plain.simulations
    );
}
