//! `pamkit cam`: moment arm and muscle displacement of a linear cam against joint angle
//! (thesis Eqs. 6.1–6.11, Figs. 6.5–6.6), beside the pulley of the same initial radius.

use crate::output::{Csv, OutDir, write_atomic};
use anyhow::{Result, bail};
use clap::Args;
use pamkit::transmission::{ContactKind, LinearCam, Pulley, Transmission};
use pamkit::units::{self, Dimension};
use pamkit_report::{LinePlot, LineStyle, Series};
use std::path::PathBuf;

/// `pamkit cam`.
#[derive(Args)]
pub struct CamArgs {
    /// Initial cam radius r0 (at the attach pose).
    #[arg(long, default_value = "1.3 cm", allow_hyphen_values = true)]
    pub r0: String,
    /// Profile slope m (length per angle), e.g. "3.8 cm/rad".
    #[arg(long, default_value = "3.8 cm/rad", allow_hyphen_values = true)]
    pub slope: String,
    /// Distance from the joint to the muscle's anchor (the link length d).
    #[arg(long, default_value = "0.55 m", allow_hyphen_values = true)]
    pub link_length: String,
    /// Joint rotation swept from the attach pose in the muscle's pulling direction.
    #[arg(long, default_value = "120 deg", allow_hyphen_values = true)]
    pub range: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/cam", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// Run `pamkit cam`.
pub fn run(a: &CamArgs) -> Result<()> {
    let r0 = units::parse(&a.r0, Dimension::Length).map_err(|e| anyhow::anyhow!("--r0: {e}"))?;
    let m = units::parse(&a.slope, Dimension::Slope).map_err(|e| anyhow::anyhow!("--slope: {e}"))?;
    let d = units::parse(&a.link_length, Dimension::Length).map_err(|e| anyhow::anyhow!("--link-length: {e}"))?;
    let range = units::parse_angle(&a.range).map_err(|e| anyhow::anyhow!("--range: {e}"))?;
    if !(range > 0.0 && range <= 2.0 * std::f64::consts::PI) {
        bail!("--range: {:?} must be between 0 and 360 deg", a.range);
    }
    let cam = LinearCam::new(r0, m, d).map_err(|e| anyhow::anyhow!("cam geometry: {e}"))?;
    let pulley: Option<Transmission> = Pulley::new(r0).ok().map(Into::into);
    let cam_t: Transmission = cam.clone().into();
    let n = 241;
    let mut csv = Csv::new(&[
        "rotation_deg",
        "moment_arm_cm",
        "muscle_displacement_cm",
        "tangent_phi_deg",
        "clamped",
        "pulley_moment_arm_cm",
        "pulley_displacement_cm",
    ])
    // No pulley of radius r0 when r0 is not positive.
    .optional(&["pulley_moment_arm_cm", "pulley_displacement_cm"]);
    for i in 0..n {
        // Rotation from the attach pose in the muscle's pulling direction (θ = −rotation).
        let rot = range * i as f64 / (n - 1) as f64;
        let s = cam_t.state(-rot);
        let contact = cam.contact(-rot);
        let clamped = match contact.kind {
            ContactKind::Tangent => 0.0,
            ContactKind::ProfileStart => -1.0,
            ContactKind::ProfileEnd => 1.0,
        };
        let (pa, pd) = pulley.as_ref().map_or((f64::NAN, f64::NAN), |p| {
            let ps = p.state(-rot);
            (ps.moment_arm * 100.0, -ps.displacement * 100.0)
        });
        csv.push(vec![
            rot.to_degrees(),
            s.moment_arm * 100.0,
            -s.displacement * 100.0,
            contact.phi.to_degrees(),
            clamped,
            pa,
            pd,
        ]);
    }
    let title = format!(
        "Linear cam r0 = {:.2} cm, m = {:.2} cm/rad, d = {:.2} m",
        r0 * 100.0,
        m * 100.0,
        d
    );
    let col = |k: usize| csv.rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    let mut arm = LinePlot::new(&title, "joint rotation from attach pose (deg)", "moment arm (cm)")
        .series(Series::new("cam", col(1)));
    let mut disp = LinePlot::new(
        &title,
        "joint rotation from attach pose (deg)",
        "muscle contraction taken up (cm)",
    )
    .series(Series::new("cam", col(2)));
    if pulley.is_some() {
        arm = arm.series(Series::new(&format!("pulley r = {:.2} cm", r0 * 100.0), col(5)).style(LineStyle::Dashed));
        disp = disp.series(Series::new(&format!("pulley r = {:.2} cm", r0 * 100.0), col(6)).style(LineStyle::Dashed));
    }
    let out = OutDir::create("--out", &a.out)?;
    csv.write(&out.path("cam.csv"))?;
    write_atomic(&out.path("cam_moment_arm.svg"), arm.to_svg().as_bytes())?;
    write_atomic(&out.path("cam_displacement.svg"), disp.to_svg().as_bytes())?;
    out.commit()?;
    let first = &csv.rows[0];
    let last = &csv.rows[n - 1];
    println!("{title}");
    println!(
        "moment arm {:.2} cm at the attach pose, {:.2} cm after {:.0}°; the muscle must contract {:.2} cm over that rotation",
        first[1],
        last[1],
        range.to_degrees(),
        last[2]
    );
    let clamped = csv.rows.iter().filter(|r| r[4] != 0.0).count();
    if clamped > 0 {
        println!("the leaving point is clamped to a profile end over {clamped} of {n} angles (thesis Fig. 6.6)");
    }
    println!(
        "wrote {}/cam.csv, cam_moment_arm.svg, cam_displacement.svg",
        a.out.display()
    );
    Ok(())
}
