//! Example figures for looking at: written when `PAMKIT_PLOT_EXAMPLES` names a folder
//! (`PAMKIT_PLOT_EXAMPLES=/tmp/plots cargo test -p pamkit-report examples`).

use crate::*;

fn write(name: &str, svg: &str) {
    xml_check::check_xml(svg).unwrap();
    if let Some(dir) = std::env::var_os("PAMKIT_PLOT_EXAMPLES") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), svg).unwrap();
    }
}

#[test]
fn step_response_four_series() {
    let styles = [
        LineStyle::Solid,
        LineStyle::Dashed,
        LineStyle::Dotted,
        LineStyle::LineAndMarkers,
    ];
    let mut p =
        LinePlot::new("Pressure step response", "time t (s)", "muscle pressure p (kPa)").vline(0.3, "valve closes");
    for (k, style) in styles.into_iter().enumerate() {
        let tau = 0.03 + 0.025 * k as f64;
        let n = if style == LineStyle::LineAndMarkers { 25 } else { 200 };
        let pts = (0..=n)
            .map(|i| {
                let t = 0.6 * i as f64 / n as f64;
                let p = if t < 0.3 {
                    500.0 * (1.0 - (-t / tau).exp())
                } else {
                    500.0 * (1.0 - (-0.3 / tau).exp()) * (-(t - 0.3) / (4.0 * tau)).exp()
                };
                (t, p)
            })
            .collect();
        p = p.series(Series::new(&format!("valve orifice {} mm", 2 + k), pts).style(style));
    }
    write("line_4series.svg", &p.to_svg());
}

#[test]
fn force_contraction_log_x() {
    let mut p = LinePlot::new(
        "Muscle force vs. contraction rate",
        "contraction rate \u{03b5}\u{0307} (1/s)",
        "force F (N)",
    )
    .x_scale(Scale::Log10)
    .legend(LegendPos::Best);
    for (k, pressure) in [200.0, 400.0, 600.0].into_iter().enumerate() {
        let pts = (0..=60)
            .map(|i| {
                let r = 10f64.powf(-2.0 + 4.0 * i as f64 / 60.0);
                (r, pressure * 1.8 / (1.0 + 0.5 * r.powf(0.6)) + 20.0 * k as f64)
            })
            .collect();
        p = p.series(Series::new(&format!("p = {pressure} kPa"), pts));
    }
    p = p.marker(Marker::new(1.0, 600.0 * 1.8 / 1.5 + 40.0, "nominal"));
    write("line_logx.svg", &p.to_svg());
}

#[test]
fn jump_height_contour_log_log() {
    let n = 49;
    let x: Vec<f64> = (0..n)
        .map(|i| 10f64.powf(1.0 + 3.0 * i as f64 / (n - 1) as f64))
        .collect();
    let y = x.clone();
    let z: Vec<Vec<f64>> = y
        .iter()
        .map(|&ky| {
            x.iter()
                .map(|&kx| {
                    let (a, b) = (kx.log10() - 2.7, ky.log10() - 2.3);
                    if a + b > 2.2 {
                        f64::NAN
                    } else {
                        0.42 * (-(a * a / 0.8 + b * b / 0.5 - 0.6 * a * b)).exp()
                    }
                })
                .collect()
        })
        .collect();
    let p = ContourPlot::new(
        "Jump height over tendon stiffness",
        "hip tendon stiffness k_hip (N/m)",
        "knee tendon stiffness k_knee (N/m)",
        "jump height h (m)",
        x,
        y,
        z,
    )
    .x_scale(Scale::Log10)
    .y_scale(Scale::Log10)
    .marker(Marker::new(10f64.powf(2.7), 10f64.powf(2.3), "optimum"));
    write("contour_loglog.svg", &p.to_svg());
}
