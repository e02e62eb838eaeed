//! `pamkit flow`: steady mass flow through the valve-to-muscle tube between two pressures.

use anyhow::{Result, bail};
use clap::Args;
use pamkit::plausibility;
use pamkit::pneumatics::{Gas, Tube, tube_mass_flow};
use pamkit::units::{self, Dimension};
use serde_json::json;

/// `pamkit flow`.
#[derive(Args)]
pub struct FlowArgs {
    /// Upstream (source) pressure; plain psi/kPa are gauge, psia/"kPa abs" absolute.
    #[arg(long, default_value = "65 psi", allow_hyphen_values = true)]
    pub source: String,
    /// Downstream (muscle) pressure.
    #[arg(long, default_value = "0 kPa", allow_hyphen_values = true)]
    pub muscle: String,
    /// Tube length.
    #[arg(long, default_value = "74 in", allow_hyphen_values = true)]
    pub tube_length: String,
    /// Tube inner diameter (the robot's 3/16 in tube reduced by 0.03 in, thesis §4.2).
    #[arg(long, default_value = "0.1575 in", allow_hyphen_values = true)]
    pub tube_diameter: String,
    /// Wall roughness.
    #[arg(long, default_value = "1e-5 m", allow_hyphen_values = true)]
    pub roughness: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parse a positive length option.
pub fn positive_length(flag: &str, s: &str) -> Result<f64> {
    let v = units::parse(s, Dimension::Length).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
    if v <= 0.0 {
        bail!("{flag}: {s:?} must be a positive length");
    }
    Ok(v)
}

/// Parse a pressure option to absolute Pa.
pub fn pressure(flag: &str, s: &str) -> Result<f64> {
    units::parse(s, Dimension::Pressure).map_err(|e| anyhow::anyhow!("{flag}: {e}"))
}

/// Parse a source-pressure option to absolute Pa, inside the plausible range of a tank.
pub fn source_pressure(flag: &str, s: &str) -> Result<f64> {
    let p = pressure(flag, s)?;
    plausibility::check(plausibility::Quantity::SourcePressure, p).map_err(|e| anyhow::anyhow!("{flag}: {s:?}: {e}"))
}

/// Run `pamkit flow`.
pub fn run(a: &FlowArgs) -> Result<()> {
    let tube = Tube {
        length: positive_length("--tube-length", &a.tube_length)?,
        diameter: positive_length("--tube-diameter", &a.tube_diameter)?,
        roughness: units::parse(&a.roughness, Dimension::Length).map_err(|e| anyhow::anyhow!("--roughness: {e}"))?,
    };
    if tube.roughness < 0.0 {
        bail!("--roughness: {:?} must not be negative", a.roughness);
    }
    let gas = Gas::default();
    let (pu, pd) = (
        source_pressure("--source", &a.source)?,
        pressure("--muscle", &a.muscle)?,
    );
    let f = tube_mass_flow(&tube, &gas, pu, pd, 0.0);
    let regime = if f.reynolds < pamkit::pneumatics::LAMINAR_RE {
        "laminar"
    } else if f.reynolds < pamkit::pneumatics::TURBULENT_RE {
        "transitional"
    } else {
        "turbulent"
    };
    if a.json {
        let v = json!({
            "mass_flow_kg_s": f.mass_flow, "reynolds": f.reynolds, "friction_factor": f.friction_factor,
            "regime": regime,
            "d_mass_flow_d_source_kg_s_Pa": f.d_mass_flow_d_up, "d_mass_flow_d_muscle_kg_s_Pa": f.d_mass_flow_d_down,
            "source_pressure_Pa_abs": pu, "muscle_pressure_Pa_abs": pd,
            "tube": {"length_m": tube.length, "inner_diameter_m": tube.diameter, "roughness_m": tube.roughness},
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "tube {:.3} m × {:.3} mm (roughness {:.1e} m), {:.1} → {:.1} kPa gauge",
            tube.length,
            tube.diameter * 1e3,
            tube.roughness,
            units::abs_to_gauge(pu) * 1e-3,
            units::abs_to_gauge(pd) * 1e-3
        );
        println!(
            "mass flow      {:.6e} kg/s  ({:.3} g/s)",
            f.mass_flow,
            f.mass_flow * 1e3
        );
        println!("Reynolds       {:.0} ({regime})", f.reynolds);
        println!("friction f_D   {:.5}", f.friction_factor);
    }
    Ok(())
}
