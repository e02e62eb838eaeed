//! `pamkit inflate`: muscle pressure step response at a fixed contraction after the
//! valve opens at t = 0 (thesis Figs. 4.5–4.6).

use super::flow::{positive_length, source_pressure};
use crate::output::{Csv, OutDir, write_atomic};
use anyhow::{Result, bail};
use clap::Args;
use pamkit::muscle::Muscle;
use pamkit::pneumatics::{Gas, InflationSetup, Tank, Tube, inflation_step_response};
use pamkit::units::{self, Dimension, abs_to_gauge};
use pamkit_report::{LinePlot, LineStyle, Series};
use std::path::PathBuf;

/// `pamkit inflate`.
#[derive(Args)]
pub struct InflateArgs {
    /// Source tank pressure (plain psi/kPa are gauge).
    #[arg(long, default_value = "65 psi", allow_hyphen_values = true)]
    pub source: String,
    /// Muscle contraction, held fixed during the fill.
    #[arg(long, default_value = "0 cm", allow_hyphen_values = true)]
    pub contraction: String,
    /// Tube inner diameter (the robot's 3/16 in tube reduced by 0.03 in, thesis §4.2).
    #[arg(long, default_value = "0.1575 in", allow_hyphen_values = true)]
    pub tube_diameter: String,
    /// Tube length.
    #[arg(long, default_value = "74 in", allow_hyphen_values = true)]
    pub tube_length: String,
    /// Source tank volume.
    #[arg(long, default_value = "1.475 L", allow_hyphen_values = true)]
    pub tank_volume: String,
    /// Simulated time after the valve opens.
    #[arg(long, default_value = "200 ms", allow_hyphen_values = true)]
    pub duration: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/inflate", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// Run `pamkit inflate`.
pub fn run(a: &InflateArgs) -> Result<()> {
    let gas = Gas::default();
    let muscle = Muscle::mesh_reference();
    let c = units::parse(&a.contraction, Dimension::Length).map_err(|e| anyhow::anyhow!("--contraction: {e}"))?;
    if !(0.0..=0.07).contains(&c) {
        bail!(
            "--contraction: {:?} is outside the mesh muscle's measured range 0–7 cm",
            a.contraction
        );
    }
    let duration = units::parse(&a.duration, Dimension::Time).map_err(|e| anyhow::anyhow!("--duration: {e}"))?;
    if !(duration > 0.0 && duration <= 60.0) {
        bail!("--duration: {:?} must be between 0 and 60 s", a.duration);
    }
    let tank_volume =
        units::parse(&a.tank_volume, Dimension::Volume).map_err(|e| anyhow::anyhow!("--tank-volume: {e}"))?;
    if tank_volume <= 0.0 {
        bail!("--tank-volume: {:?} must be a positive volume", a.tank_volume);
    }
    let tube = Tube {
        length: positive_length("--tube-length", &a.tube_length)?,
        diameter: positive_length("--tube-diameter", &a.tube_diameter)?,
        roughness: 1e-5,
    };
    let source = source_pressure("--source", &a.source)?;
    let muscle_p0 = gas.atmosphere;
    if source <= muscle_p0 {
        bail!(
            "--source: {:?} ({:.1} kPa gauge) is not above the unpressurized muscle's {:.1} kPa gauge: nothing would flow in",
            a.source,
            abs_to_gauge(source) * 1e-3,
            abs_to_gauge(muscle_p0) * 1e-3
        );
    }
    let setup = InflationSetup {
        gas,
        tank: Tank { volume: tank_volume },
        tube,
        source_pressure: source,
        muscle_volume: muscle.volume(c).0,
        muscle_pressure: muscle_p0,
    };
    let dt = 2e-5;
    let samples = inflation_step_response(&setup, duration, dt, 50);
    let mut csv = Csv::new(&[
        "time_s",
        "muscle_pressure_kPa",
        "tank_pressure_kPa",
        "mass_flow_kg_s",
        "muscle_air_mass_kg",
        "tank_air_mass_kg",
    ]);
    for s in &samples {
        csv.push(vec![
            s.time,
            abs_to_gauge(s.muscle_pressure) * 1e-3,
            abs_to_gauge(s.tank_pressure) * 1e-3,
            s.mass_flow,
            s.muscle_mass,
            s.tank_mass,
        ]);
    }
    let end = samples.last().map_or(muscle_p0, |s| s.muscle_pressure);
    let rise = end - muscle_p0;
    let t_at = |frac: f64| {
        samples
            .iter()
            .find(|s| s.muscle_pressure - muscle_p0 >= frac * rise)
            .map(|s| s.time)
    };
    let mut plot = LinePlot::new(
        &format!(
            "Muscle pressure step response — {:.0} kPa source, {:.2} mm × {:.2} m tube",
            abs_to_gauge(source) * 1e-3,
            tube.diameter * 1e3,
            tube.length
        ),
        "time since valve opened (ms)",
        "pressure (kPa gauge)",
    );
    plot = plot
        .series(Series::new(
            "muscle",
            samples
                .iter()
                .map(|s| (s.time * 1e3, abs_to_gauge(s.muscle_pressure) * 1e-3))
                .collect(),
        ))
        .series(
            Series::new(
                "source tank",
                samples
                    .iter()
                    .map(|s| (s.time * 1e3, abs_to_gauge(s.tank_pressure) * 1e-3))
                    .collect(),
            )
            .style(LineStyle::Dashed),
        );
    let out = OutDir::create("--out", &a.out)?;
    csv.write(&out.path("inflate.csv"))?;
    write_atomic(&out.path("inflate.svg"), plot.to_svg().as_bytes())?;
    out.commit()?;
    println!(
        "muscle at {:.1} cm contraction ({:.1} cm³ with dead volume), tank {:.3} L at {:.1} kPa gauge",
        c * 100.0,
        setup.muscle_volume * 1e6,
        tank_volume * 1e3,
        abs_to_gauge(source) * 1e-3
    );
    let ms = |t: Option<f64>| t.map_or("not reached".to_string(), |t| format!("{:.1} ms", t * 1e3));
    println!(
        "pressure after {:.0} ms: {:.1} kPa gauge",
        duration * 1e3,
        abs_to_gauge(end) * 1e-3
    );
    println!("rise to 63 %: {}, to 90 %: {}", ms(t_at(0.63)), ms(t_at(0.9)));
    println!("wrote {}/inflate.csv and inflate.svg", a.out.display());
    Ok(())
}
