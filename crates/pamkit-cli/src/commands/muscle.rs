//! `pamkit muscle force-map`: force against contraction at several pressures (Figs. 4.7, 6.2).

use crate::output::{Csv, OutDir, write_atomic};
use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use pamkit::muscle::{ForceModel, MeshSmooth, MuscleForce, PolySurface};
use pamkit::units::{self, Dimension, abs_to_gauge};
use pamkit_report::{LinePlot, Series};
use std::path::PathBuf;

/// Muscle model commands.
#[derive(Subcommand)]
pub enum MuscleCommand {
    /// Force against contraction at several pressures: CSV and SVG.
    ForceMap(ForceMapArgs),
}

/// `pamkit muscle force-map`.
#[derive(Args)]
pub struct ForceMapArgs {
    /// Pressures (gauge unless written psia / "kPa abs"), comma-separated.
    #[arg(
        long,
        default_value = "50kPa,100kPa,150kPa,200kPa,250kPa,300kPa,345kPa,65psi",
        allow_hyphen_values = true
    )]
    pub pressures: String,
    /// Force model: mesh_smooth (default), mesh_smooth_raw (reference x0 polynomial throughout) or reference_cubic.
    #[arg(long, default_value = "mesh_smooth", allow_hyphen_values = true)]
    pub model: String,
    /// Largest contraction plotted.
    #[arg(long, default_value = "8 cm", allow_hyphen_values = true)]
    pub max_contraction: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/force-map", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// Run a muscle command.
pub fn run(cmd: &MuscleCommand) -> Result<()> {
    match cmd {
        MuscleCommand::ForceMap(a) => force_map(a),
    }
}

fn force_map(a: &ForceMapArgs) -> Result<()> {
    let model = match a.model.as_str() {
        "mesh_smooth" => MuscleForce::MeshSmooth(MeshSmooth::new(true)),
        "mesh_smooth_raw" => MuscleForce::MeshSmooth(MeshSmooth::new(false)),
        "reference_cubic" => MuscleForce::Surface(PolySurface::mesh_reference_cubic()),
        other => bail!("--model: {other:?} is not a model: expected mesh_smooth, mesh_smooth_raw or reference_cubic"),
    };
    let mut pressures = Vec::new();
    for item in a.pressures.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let p = units::parse(item, Dimension::Pressure).map_err(|e| anyhow::anyhow!("--pressures: {e}"))?;
        pressures.push(abs_to_gauge(p));
    }
    if pressures.is_empty() {
        bail!("--pressures: give at least one pressure, e.g. 200kPa,300kPa");
    }
    let c_max =
        units::parse(&a.max_contraction, Dimension::Length).map_err(|e| anyhow::anyhow!("--max-contraction: {e}"))?;
    if c_max <= 0.0 {
        bail!("--max-contraction: {:?} must be positive", a.max_contraction);
    }
    let n = 161;
    let cs: Vec<f64> = (0..n).map(|i| c_max * i as f64 / (n - 1) as f64).collect();
    let mut header = vec!["contraction_cm".to_string()];
    header.extend(pressures.iter().map(|p| format!("force_N_at_{:.0}_kPa", p * 1e-3)));
    let mut csv = Csv::with_header(header);
    for &c in &cs {
        let mut row = vec![c * 100.0];
        row.extend(pressures.iter().map(|&p| model.eval(p, c).force));
        csv.rows.push(row);
    }
    let mut plot = LinePlot::new(
        &format!("Muscle force against contraction ({})", a.model),
        "contraction (cm)",
        "force (N)",
    );
    for (k, p) in pressures.iter().enumerate() {
        plot = plot.series(Series::new(
            &format!("{:.0} kPa", p * 1e-3),
            csv.rows.iter().map(|r| (r[0], r[k + 1])).collect(),
        ));
    }
    let out = OutDir::create("--out", &a.out)?;
    csv.write(&out.path("force_map.csv"))?;
    write_atomic(&out.path("force_map.svg"), plot.to_svg().as_bytes())?;
    out.commit()?;
    for (k, p) in pressures.iter().enumerate() {
        let f0 = csv.rows[0][k + 1];
        let free = csv.rows.iter().find(|r| r[k + 1] <= 0.0).map(|r| r[0]);
        println!(
            "{:>6.0} kPa: {:>7.1} N at rest, free contraction {}",
            p * 1e-3,
            f0,
            free.map_or(format!("> {:.1} cm", c_max * 100.0), |x| format!("{x:.2} cm"))
        );
    }
    println!("wrote {}/force_map.csv and force_map.svg", a.out.display());
    Ok(())
}
