//! The 1-DOF pneumatic knee exoskeleton of thesis §6.1 (Figs. 6.3–6.4): assistance torque
//! versus knee flexion for a pulley or a lever arm, and the lever's mounting-angle × length study.
//!
//! # Model and assumptions
//!
//! - **Muscles.** Each leg carries four of the thesis robot's mesh muscles
//!   ([`Muscle::mesh_reference`]; the thesis does not characterise the exoskeleton's own
//!   muscles, so the robot's are used): two *chains* in parallel, each chain two muscles in
//!   series (§6.1, Fig. 6.3). Two equal muscles in series carry the same tension and share the
//!   chain's contraction, each contracting `c/2`; that is exactly one muscle of length scale 2
//!   (`F₂(p, c) = F(p, c/2)`, the crate's length-scaling rule), which [`knee_exo_chain`] returns.
//!   Two chains in parallel double the force: `F_total(p, c) = 2·F(p, c/2)`.
//! - **Pressure.** All four muscles are held at one fixed gauge pressure `p` (the exoskeleton's
//!   proportional myoelectric control sets the pressure; the curves are the torque available at
//!   that setting). The mesh model's force is proportional to pressure above ≈ 290 kPa (where
//!   its free contraction is held constant), so there the torque *shape*, and every optimum, is
//!   pressure-independent; below it the free contraction shrinks slightly with pressure.
//!   The default, [`KNEE_EXO_DEFAULT_PRESSURE`] = 150 kPa, is chosen so that the thesis' final
//!   design (5 cm lever at 0°) delivers the thesis' assistance target, 15–20 N·m mean over
//!   20°–0° flexion (≈ 18.0 N·m; [`knee_exo_pressure_for_mean_torque`] gives 15, 17.5 and
//!   20 N·m at ≈ 125, 146 and 166 kPa). The robot studies' 550 kPa would give ≈ 66.5 N·m,
//!   3–4× the target, with the same shape.
//! - **Attachment and kinematics.** The unpressurized chain is attached taut at zero
//!   contraction at 90° flexion ([`KNEE_EXO_ATTACH_FLEXION`]) so the wearer can sit. The chain is
//!   inextensible (no series tendon, no strap compliance), so its contraction follows the
//!   transmission: `c(q) = −displacement(θ)`, `θ = q − 90°`, q = knee flexion (the
//!   [`crate::transmission`] sign convention: extension from 90° to 0° makes θ negative and
//!   shortens the path). Where the path is *longer* than at attach (`c < 0`, possible only for a
//!   lever whose moment arm is negative near 90°, i.e. a negative mounting angle) the chain is
//!   stretched and the muscle model's stretched branch `f0 − k·x` applies; such designs break the
//!   §6.1 requirement that the muscle be at its longest at 90° (the unpressurized muscle would
//!   have to stretch when the wearer sits), so [`ExoCurve::min_contraction`] reports it and the
//!   study's `best` excludes them.
//! - **Torque.** `τ(q) = a(θ)·F_total(p, c(q))`, positive = knee-extension assistance, with a
//!   the transmission's moment arm. By virtual work this is `τ = F_total·(−dc/dq)`, so
//!   `∫₀^{90°} τ dq = ∫₀^{c(0°)} F_total dc` (checked in the tests). No friction, no strap or
//!   frame compliance, no joint damping, quasi-static (no muscle dynamics).
//! - **Lever geometry** ([`Lever`]): knee at the origin, thigh along +y, muscle anchor on the
//!   thigh axis at `D` = 0.3 m above the knee (the assumption of [`Lever::knee_exoskeleton`];
//!   the thesis does not print it), lever tip `b·(cos(α − q), sin(α − q))`, α the mounting angle
//!   above the anterior horizontal at full extension (the thesis' "relative to the horizontal
//!   (ground) plane" for a standing wearer).
//! - **Mean torque.** The mean over 20°–0° flexion is the trapezoid integral of the sampled
//!   curve over that window (linear interpolation at the window ends) divided by 20°
//!   ([`knee_exo_window_mean`]).
//!
//! # Findings under this model (default pressure; shapes identical above ≈ 290 kPa)
//!
//! Holding, as in the thesis: the pulley's torque is largest at 90° and falls monotonically to
//! 0°, following the force–contraction curve; a 0°-mounted lever peaks at a much smaller flexion
//! (≈ 22° for 5 cm) and beats the 5 cm pulley's 20°–0° mean by ≈ 65 %; among mountings that keep
//! the muscle at its longest at 90° (α ≥ 0), 0° maximises the 20°–0° mean for every length, and
//! the peak moves to larger flexion with α (roughly α + 20°); longer 0° levers raise the peak
//! torque and move it toward larger flexion. Not holding: the 20°–0° mean keeps rising with
//! length up to ≈ 8.2–8.4 cm (the two-in-series chain's free contraction is ≈ 15 cm, so a 5 cm
//! lever uses only part of it), not at the thesis' 4–5 cm (a 5 cm lever gets ≈ 87–88 % of the
//! optimum); and if the chain may be stretched (α < 0), a 5 cm lever's mean is largest near
//! α ≈ −17° (≈ 5 % above 0°), and longer levers at more negative angles do better still (the
//! unconstrained search ends at its grid corner, 10 cm at −30°).
//!
//! ```
//! use pamkit::design::{ExoTransmission, KNEE_EXO_DEFAULT_PRESSURE, exo_torque_curve};
//! let lever = exo_torque_curve(&ExoTransmission::lever(0.05, 0.0), KNEE_EXO_DEFAULT_PRESSURE, 181)?;
//! let pulley = exo_torque_curve(&ExoTransmission::pulley(0.05), KNEE_EXO_DEFAULT_PRESSURE, 181)?;
//! assert!(lever.peak_flexion_deg < 30.0 && pulley.peak_flexion_deg == 90.0);
//! assert!(lever.mean_torque_20_to_0 > pulley.mean_torque_20_to_0);
//! assert!((15.0..20.0).contains(&lever.mean_torque_20_to_0)); // the thesis' 15–20 N·m target
//! # Ok::<(), pamkit::transmission::TransmissionError>(())
//! ```

use std::f64::consts::FRAC_PI_2;

use crate::muscle::Muscle;
use crate::transmission::{Lever, Pulley, Transmission, TransmissionError, require_non_negative, require_positive};

/// Knee flexion at which the unpressurized muscles are attached at zero contraction, rad (90°).
pub const KNEE_EXO_ATTACH_FLEXION: f64 = FRAC_PI_2;

/// Muscles in series in each chain (thesis §6.1).
pub const KNEE_EXO_MUSCLES_IN_SERIES: f64 = 2.0;

/// Chains acting in parallel on each leg (thesis §6.1).
pub const KNEE_EXO_CHAINS_IN_PARALLEL: f64 = 2.0;

/// Default muscle gauge pressure, Pa: 150 kPa puts the thesis' 5 cm / 0° lever inside its
/// 15–20 N·m assistance target (mean over 20°–0°); see the module doc.
pub const KNEE_EXO_DEFAULT_PRESSURE: f64 = 150e3;

/// Radius of the reference pulley of Fig. 6.4, m.
pub const KNEE_EXO_PULLEY_RADIUS: f64 = 0.05;

/// Samples per curve in [`knee_exo_study`] (0.5° spacing from 90° to 0°).
pub const KNEE_EXO_STUDY_POINTS: usize = 181;

/// The assistance window of the thesis' target (flexion, degrees): 20° down to 0°.
pub const KNEE_EXO_WINDOW_DEG: (f64, f64) = (0.0, 20.0);

/// Contraction below which a chain counts as stretched past its attach length, m (round-off).
const STRETCH_TOLERANCE: f64 = 1e-12;

/// How the muscle chains drive the knee. SI units (m, rad).
#[derive(Debug, Clone, PartialEq)]
pub enum ExoTransmission {
    /// Constant moment arm `radius`.
    Pulley {
        /// Pulley radius, m.
        radius: f64,
    },
    /// A lever on the shank pulled by muscles anchored on the thigh ([`Lever`] geometry).
    Lever {
        /// Lever length b, m.
        length: f64,
        /// Mounting angle α above the anterior horizontal at full extension, rad.
        mounting_angle: f64,
        /// Distance D of the muscle anchor above the knee on the thigh axis, m (> b).
        anchor_distance: f64,
    },
}

impl ExoTransmission {
    /// A pulley of `radius` m.
    pub fn pulley(radius: f64) -> Self {
        ExoTransmission::Pulley { radius }
    }

    /// A lever of `length` m at `mounting_angle` rad with the default anchor distance of
    /// [`Lever::knee_exoskeleton`] (0.3 m).
    pub fn lever(length: f64, mounting_angle: f64) -> Self {
        ExoTransmission::Lever {
            length,
            mounting_angle,
            anchor_distance: Lever::knee_exoskeleton().anchor_distance(),
        }
    }

    /// The validated transmission, attached at [`KNEE_EXO_ATTACH_FLEXION`].
    pub fn build(&self) -> Result<Transmission, TransmissionError> {
        Ok(match *self {
            ExoTransmission::Pulley { radius } => Pulley::new(radius)?.into(),
            ExoTransmission::Lever {
                length,
                mounting_angle,
                anchor_distance,
            } => Lever::new(length, mounting_angle, anchor_distance, KNEE_EXO_ATTACH_FLEXION)?.into(),
        })
    }

    /// A short description, e.g. `"lever b = 5.0 cm, α = 0.0°"`.
    pub fn label(&self) -> String {
        match *self {
            ExoTransmission::Pulley { radius } => format!("pulley r = {:.1} cm", radius * 100.0),
            ExoTransmission::Lever {
                length, mounting_angle, ..
            } => format!(
                "lever b = {:.1} cm, α = {:.1}°",
                length * 100.0,
                mounting_angle.to_degrees()
            ),
        }
    }
}

/// One muscle chain (two mesh muscles in series): the reference muscle at length scale 2.
pub fn knee_exo_chain() -> Muscle {
    Muscle {
        length_scale: KNEE_EXO_MUSCLES_IN_SERIES,
        ..Muscle::mesh_reference()
    }
}

/// The exoskeleton's state at one knee flexion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExoPoint {
    /// Knee flexion q, rad.
    pub flexion: f64,
    /// Chain contraction `c = −displacement(q − 90°)`, m (negative: stretched past attach).
    pub contraction: f64,
    /// Total muscle tension of both chains, N.
    pub force: f64,
    /// Transmission moment arm, m.
    pub moment_arm: f64,
    /// Assistance torque `moment_arm·force`, N·m (positive = extension).
    pub torque: f64,
}

/// The state at knee flexion `flexion` (rad) for a transmission built by
/// [`ExoTransmission::build`], the chain of [`knee_exo_chain`] and muscle gauge pressure (Pa).
pub fn knee_exo_point(transmission: &Transmission, chain: &Muscle, pressure_gauge: f64, flexion: f64) -> ExoPoint {
    let s = transmission.state(flexion - KNEE_EXO_ATTACH_FLEXION);
    let contraction = -s.displacement;
    let force = KNEE_EXO_CHAINS_IN_PARALLEL * chain.force(pressure_gauge, contraction).force;
    ExoPoint {
        flexion,
        contraction,
        force,
        moment_arm: s.moment_arm,
        torque: s.moment_arm * force,
    }
}

/// An assistance torque curve from 90° to 0° flexion.
#[derive(Debug, Clone, PartialEq)]
pub struct ExoCurve {
    /// The transmission's [`ExoTransmission::label`].
    pub label: String,
    /// The transmission evaluated.
    pub transmission: ExoTransmission,
    /// Muscle gauge pressure, Pa.
    pub pressure_gauge: f64,
    /// Knee flexion samples, degrees, from 90 down to 0 (evenly spaced, ends exact).
    pub flexion_deg: Vec<f64>,
    /// Assistance torque at each sample, N·m (positive = extension).
    pub torque: Vec<f64>,
    /// Mean torque over 20°–0° flexion, N·m ([`knee_exo_window_mean`]).
    pub mean_torque_20_to_0: f64,
    /// Largest sampled torque, N·m.
    pub peak_torque: f64,
    /// Flexion of the largest sampled torque (the first, from 90°, on ties), degrees.
    pub peak_flexion_deg: f64,
    /// Smallest chain contraction over the samples, m: negative when the path is longer than at
    /// attach somewhere (the chain stretched, breaking the §6.1 attach requirement).
    pub min_contraction: f64,
}

impl ExoCurve {
    /// Whether the chain never stretches past its attach length (the §6.1 requirement that the
    /// unpressurized muscle be at its longest at 90° flexion).
    pub fn keeps_muscle_unstretched(&self) -> bool {
        self.min_contraction >= -STRETCH_TOLERANCE
    }
}

/// Assistance torque of `t` at gauge pressure `pressure_gauge` (Pa, ≥ 0) on `points` (≥ 2)
/// flexions evenly spaced from 90° down to 0°.
pub fn exo_torque_curve(
    t: &ExoTransmission,
    pressure_gauge: f64,
    points: usize,
) -> Result<ExoCurve, TransmissionError> {
    curve_with_chain(t, &knee_exo_chain(), pressure_gauge, points)
}

fn curve_with_chain(
    t: &ExoTransmission,
    chain: &Muscle,
    pressure_gauge: f64,
    points: usize,
) -> Result<ExoCurve, TransmissionError> {
    require_non_negative("exoskeleton muscle gauge pressure", pressure_gauge, "Pa")?;
    if points < 2 {
        return Err(TransmissionError::Parameter {
            name: "exoskeleton curve points",
            value: points as f64,
            unit: "samples",
            expected: "at least 2",
        });
    }
    let transmission = t.build()?;
    let top = KNEE_EXO_ATTACH_FLEXION.to_degrees();
    let mut flexion_deg = Vec::with_capacity(points);
    let mut torque = Vec::with_capacity(points);
    let (mut peak_torque, mut peak_flexion_deg) = (f64::NEG_INFINITY, top);
    let mut min_contraction = f64::INFINITY;
    for i in 0..points {
        let q_deg = if i + 1 == points {
            0.0
        } else {
            top * (1.0 - i as f64 / (points - 1) as f64)
        };
        let pt = knee_exo_point(&transmission, chain, pressure_gauge, q_deg.to_radians());
        if pt.torque > peak_torque {
            (peak_torque, peak_flexion_deg) = (pt.torque, q_deg);
        }
        min_contraction = min_contraction.min(pt.contraction);
        flexion_deg.push(q_deg);
        torque.push(pt.torque);
    }
    let (lo, hi) = KNEE_EXO_WINDOW_DEG;
    Ok(ExoCurve {
        label: t.label(),
        transmission: t.clone(),
        pressure_gauge,
        mean_torque_20_to_0: knee_exo_window_mean(&flexion_deg, &torque, lo, hi),
        flexion_deg,
        torque,
        peak_torque,
        peak_flexion_deg,
        min_contraction,
    })
}

/// Mean of the piecewise-linear curve through `(x[i], y[i])` over `[lo, hi]`: the trapezoid
/// integral over the part of the window the samples cover, divided by that covered width.
/// The samples may run in either direction (monotone); the window ends need not be samples.
/// NaN if the samples do not overlap the window (or `lo ≥ hi`).
pub fn knee_exo_window_mean(x: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    let (mut area, mut width) = (0.0, 0.0);
    for i in 1..x.len().min(y.len()) {
        let (xa, xb, ya, yb) = (x[i - 1], x[i], y[i - 1], y[i]);
        let (s0, s1) = (xa.min(xb).max(lo), xa.max(xb).min(hi));
        if s1 <= s0 {
            continue;
        }
        let at = |s: f64| ya + (yb - ya) * (s - xa) / (xb - xa);
        area += 0.5 * (at(s0) + at(s1)) * (s1 - s0);
        width += s1 - s0;
    }
    if width > 0.0 { area / width } else { f64::NAN }
}

/// The gauge pressure (Pa) at which `t` delivers `target_mean_torque` (N·m, > 0) mean over
/// 20°–0° flexion ([`KNEE_EXO_STUDY_POINTS`] samples), by bisection (the mesh muscle's force
/// rises monotonically with pressure). Errors if the design cannot reach the target below 100 MPa.
pub fn knee_exo_pressure_for_mean_torque(
    t: &ExoTransmission,
    target_mean_torque: f64,
) -> Result<f64, TransmissionError> {
    require_positive("exoskeleton target mean torque", target_mean_torque, "N·m")?;
    let chain = knee_exo_chain();
    let mean = |p: f64| -> Result<f64, TransmissionError> {
        Ok(curve_with_chain(t, &chain, p, KNEE_EXO_STUDY_POINTS)?.mean_torque_20_to_0)
    };
    let mut hi = 1e6;
    while mean(hi)? < target_mean_torque {
        hi *= 2.0;
        if hi > 1e8 {
            return Err(TransmissionError::Parameter {
                name: "exoskeleton target mean torque",
                value: target_mean_torque,
                unit: "N·m",
                expected: "a mean 20°–0° torque the design reaches below 100 MPa",
            });
        }
    }
    crate::bisect::bisect(0.0, hi, 60, &mut |mid| Ok(mean(mid)? < target_mean_torque))
}

/// The §6.1 design study (Fig. 6.4) at one muscle gauge pressure.
#[derive(Debug, Clone, PartialEq)]
pub struct ExoStudy {
    /// The 5 cm pulley (constant moment arm).
    pub pulley: ExoCurve,
    /// 5 cm levers at mounting angles −30°, −15°, …, 60° (Fig. 6.4a); the negative angles
    /// stretch the chain near 90° (see [`ExoCurve::min_contraction`]).
    pub by_angle: Vec<ExoCurve>,
    /// 0°-mounted levers of 2, 3, …, 7 cm (Fig. 6.4b).
    pub by_length: Vec<ExoCurve>,
    /// Highest 20°–0° mean torque over the grid [`KNEE_EXO_SEARCH_ANGLES_DEG`] ×
    /// [`KNEE_EXO_SEARCH_LENGTHS_CM`] among levers that keep the muscle unstretched.
    pub best: ExoCurve,
    /// The same search without the unstretched requirement (the chain may be stretched near 90°).
    pub best_unconstrained: ExoCurve,
}

/// Mounting angles of the study's fine search: (first, last, step), degrees.
pub const KNEE_EXO_SEARCH_ANGLES_DEG: (f64, f64, f64) = (-30.0, 60.0, 1.0);

/// Lever lengths of the study's fine search: (first, last, step), cm (beyond Fig. 6.4b's
/// 2–7 cm so the length optimum, ≈ 8 cm under this model, lies inside the grid).
pub const KNEE_EXO_SEARCH_LENGTHS_CM: (f64, f64, f64) = (1.0, 10.0, 0.1);

fn steps((first, last, step): (f64, f64, f64)) -> Vec<f64> {
    let n = ((last - first) / step).round() as usize;
    (0..=n).map(|i| first + step * i as f64).collect()
}

/// Pulley, Fig. 6.4a/b lever families and the best lever, at gauge pressure `pressure_gauge` (Pa).
pub fn knee_exo_study(pressure_gauge: f64) -> Result<ExoStudy, TransmissionError> {
    knee_exo_study_with(pressure_gauge, &Muscle::mesh_reference())
}

/// [`knee_exo_study`] with chains of `muscle` (two in series) instead of the reference mesh
/// muscle — e.g. another force model, for the ch. 6 ablation.
pub fn knee_exo_study_with(pressure_gauge: f64, muscle: &Muscle) -> Result<ExoStudy, TransmissionError> {
    let chain = Muscle {
        length_scale: KNEE_EXO_MUSCLES_IN_SERIES * muscle.length_scale,
        ..muscle.clone()
    };
    let n = KNEE_EXO_STUDY_POINTS;
    let curve = |t: ExoTransmission| curve_with_chain(&t, &chain, pressure_gauge, n);
    let pulley = curve(ExoTransmission::pulley(KNEE_EXO_PULLEY_RADIUS))?;
    let by_angle = steps((-30.0, 60.0, 15.0))
        .into_iter()
        .map(|a| curve(ExoTransmission::lever(0.05, a.to_radians())))
        .collect::<Result<Vec<_>, _>>()?;
    let by_length = steps((2.0, 7.0, 1.0))
        .into_iter()
        .map(|b| curve(ExoTransmission::lever(b * 1e-2, 0.0)))
        .collect::<Result<Vec<_>, _>>()?;
    // The grid's first length at 0° (a 0° lever never stretches the muscle) starts both searches.
    let first = curve(ExoTransmission::lever(KNEE_EXO_SEARCH_LENGTHS_CM.0 * 1e-2, 0.0))?;
    let (mut best, mut best_unconstrained) = (first.clone(), first);
    let better = |c: &ExoCurve, b: &ExoCurve| c.mean_torque_20_to_0 > b.mean_torque_20_to_0;
    for a in steps(KNEE_EXO_SEARCH_ANGLES_DEG) {
        for b in steps(KNEE_EXO_SEARCH_LENGTHS_CM) {
            let c = curve(ExoTransmission::lever(b * 1e-2, a.to_radians()))?;
            if c.keeps_muscle_unstretched() && better(&c, &best) {
                best = c.clone();
            }
            if better(&c, &best_unconstrained) {
                best_unconstrained = c;
            }
        }
    }
    Ok(ExoStudy {
        pulley,
        by_angle,
        by_length,
        best,
        best_unconstrained,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::MeshSmooth;
    use approx::assert_relative_eq;

    fn lever_params(c: &ExoCurve) -> (f64, f64) {
        match c.transmission {
            ExoTransmission::Lever {
                length, mounting_angle, ..
            } => (length, mounting_angle.to_degrees()),
            ExoTransmission::Pulley { .. } => panic!("not a lever"),
        }
    }

    #[test]
    fn pulley_curve_is_radius_times_twice_the_half_contraction_force() {
        let m = Muscle::mesh_reference();
        for p in [150e3, 550e3] {
            for r in [0.03, 0.05] {
                let c = exo_torque_curve(&ExoTransmission::pulley(r), p, 91).unwrap();
                assert_eq!(c.flexion_deg.len(), 91);
                assert_eq!((c.flexion_deg[0], c.flexion_deg[90]), (90.0, 0.0));
                for i in [0, 10, 45, 70, 90] {
                    let q = c.flexion_deg[i];
                    assert_relative_eq!(q, 90.0 - i as f64, epsilon = 1e-12);
                    let dq = (90.0 - q).to_radians();
                    let expect = r * 2.0 * m.force(p, r * dq / 2.0).force;
                    assert_relative_eq!(c.torque[i], expect, max_relative = 1e-12);
                }
            }
        }
        // Fully by hand at 550 kPa, 5 cm: at 90° both chains give 2·f0 = 2·1.966409 N/kPa·550 kPa.
        let c = exo_torque_curve(&ExoTransmission::pulley(0.05), 550e3, 91).unwrap();
        assert_relative_eq!(c.torque[0], 0.05 * 2.0 * 1.966409 * 550.0, max_relative = 1e-12);
        // At 0°: each muscle contracts x = 5 cm·(π/2)/2 on the cubic (x − x0)²(αx + β).
        let (g, x) = (550.0, 5.0 * FRAC_PI_2 / 2.0);
        let x0 = MeshSmooth::default().max_contraction_cm(g).0;
        let (f0, k) = (1.966409 * g, 0.35541599 * g);
        let f =
            f0 - k * x + (2.0 * k * x0 - 3.0 * f0) / x0.powi(2) * x * x + (2.0 * f0 - k * x0) / x0.powi(3) * x.powi(3);
        assert_relative_eq!(c.torque[90], 0.05 * 2.0 * f, max_relative = 1e-9);
        assert!(c.keeps_muscle_unstretched());
    }

    #[test]
    fn torque_is_force_times_contraction_rate_and_conserves_work() {
        let chain = knee_exo_chain();
        let p = 300e3;
        let designs = [
            ExoTransmission::pulley(0.05),
            ExoTransmission::lever(0.05, 0.0),
            ExoTransmission::lever(0.07, 0.5),
            ExoTransmission::lever(0.04, -0.5), // stretched near 90°: the stretched branch
        ];
        for t in &designs {
            let tr = t.build().unwrap();
            let at = |q: f64| knee_exo_point(&tr, &chain, p, q);
            // τ = F·(−dc/dq) by central differences.
            for k in 1..30 {
                let q = FRAC_PI_2 * k as f64 / 30.0;
                let h = 1e-6;
                let dc_dq = (at(q + h).contraction - at(q - h).contraction) / (2.0 * h);
                let pt = at(q);
                assert!(
                    (pt.torque - pt.force * -dc_dq).abs() < 1e-6 * pt.force.max(1.0),
                    "{t:?} q = {q}: τ = {} but F·(−dc/dq) = {}",
                    pt.torque,
                    pt.force * -dc_dq
                );
            }
            // ∫₀^{90°} τ dq (Simpson over the curve) = ∫₀^{c(0°)} F dc (Simpson over contraction),
            // also across a non-monotone c(q).
            let simpson = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
                let n = 4000;
                let h = (b - a) / n as f64;
                let mut s = f(a) + f(b);
                for i in 1..n {
                    s += f(a + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 };
                }
                s * h / 3.0
            };
            let work_joint = simpson(&|q| at(q).torque, 0.0, FRAC_PI_2);
            let force = |c: f64| KNEE_EXO_CHAINS_IN_PARALLEL * chain.force(p, c).force;
            let work_muscle = simpson(&force, 0.0, at(0.0).contraction);
            assert_relative_eq!(work_joint, work_muscle, max_relative = 1e-6);
            // The curve's samples are the same points.
            let c = exo_torque_curve(t, p, 19).unwrap();
            for (q, tau) in c.flexion_deg.iter().zip(&c.torque) {
                assert_eq!(*tau, at(q.to_radians()).torque);
            }
        }
    }

    #[test]
    fn chain_is_two_in_series_and_two_in_parallel() {
        let single = Muscle::mesh_reference();
        let tr = ExoTransmission::lever(0.05, 0.2).build().unwrap();
        for q in [0.0, 0.4, 1.0, 1.5] {
            let pt = knee_exo_point(&tr, &knee_exo_chain(), 250e3, q);
            let expect = 2.0 * single.force(250e3, pt.contraction / 2.0).force;
            assert_relative_eq!(pt.force, expect, max_relative = 1e-12);
            assert_relative_eq!(pt.torque, pt.moment_arm * expect, max_relative = 1e-12);
        }
    }

    #[test]
    fn pulley_torque_peaks_at_90_and_falls_monotonically() {
        for p in [KNEE_EXO_DEFAULT_PRESSURE, 550e3] {
            let c = exo_torque_curve(&ExoTransmission::pulley(0.05), p, 181).unwrap();
            assert_eq!(c.peak_flexion_deg, 90.0);
            assert_eq!(c.peak_torque, c.torque[0]);
            for w in c.torque.windows(2) {
                assert!(w[1] < w[0], "pulley torque must fall with extension: {w:?}");
            }
        }
    }

    #[test]
    fn window_mean_by_trapezoid() {
        // Constant curve: the constant, with window ends on or off the samples.
        let x: Vec<f64> = (0..=18).map(|i| 90.0 - 5.0 * i as f64).collect();
        let flat = vec![12.5; x.len()];
        assert_relative_eq!(knee_exo_window_mean(&x, &flat, 0.0, 20.0), 12.5, max_relative = 1e-14);
        assert_relative_eq!(knee_exo_window_mean(&x, &flat, 3.0, 17.5), 12.5, max_relative = 1e-14);
        // Linear curve: exact, the value at the window's midpoint.
        let line: Vec<f64> = x.iter().map(|q| 2.0 + 0.3 * q).collect();
        assert_relative_eq!(
            knee_exo_window_mean(&x, &line, 0.0, 20.0),
            2.0 + 0.3 * 10.0,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            knee_exo_window_mean(&x, &line, 3.0, 17.0),
            2.0 + 0.3 * 10.0,
            max_relative = 1e-14
        );
        // A hand trapezoid: samples (0, 0), (10, 10), (20, 40) → area 50 + 250 = 300, mean 15.
        assert_relative_eq!(
            knee_exo_window_mean(&[20.0, 10.0, 0.0], &[40.0, 10.0, 0.0], 0.0, 20.0),
            15.0,
            max_relative = 1e-14
        );
        assert!(knee_exo_window_mean(&x, &flat, 100.0, 120.0).is_nan());
        // The curve's own mean agrees with a fine independent average of τ over 20°–0°.
        let c = exo_torque_curve(&ExoTransmission::lever(0.05, 0.0), 550e3, 181).unwrap();
        let tr = ExoTransmission::lever(0.05, 0.0).build().unwrap();
        let chain = knee_exo_chain();
        let n = 20_000;
        let avg = (0..n)
            .map(|i| knee_exo_point(&tr, &chain, 550e3, (20.0 * (i as f64 + 0.5) / n as f64).to_radians()).torque)
            .sum::<f64>()
            / n as f64;
        assert_relative_eq!(c.mean_torque_20_to_0, avg, max_relative = 1e-4);
    }

    #[test]
    fn lever_at_zero_degrees_peaks_at_smaller_flexion_than_pulley() {
        let s = knee_exo_study(KNEE_EXO_DEFAULT_PRESSURE).unwrap();
        let zero = &s.by_angle[2];
        assert_eq!(lever_params(zero), (0.05, 0.0));
        assert!(zero.peak_flexion_deg < s.pulley.peak_flexion_deg);
        assert!(
            zero.peak_flexion_deg > 15.0 && zero.peak_flexion_deg < 30.0,
            "{}",
            zero.peak_flexion_deg
        );
        // The lever's torque is zero at attach (the lever points straight down) ...
        assert!(zero.torque[0].abs() < 1e-9);
        // ... and it beats the same-size pulley in the 20°–0° window.
        assert!(zero.mean_torque_20_to_0 > s.pulley.mean_torque_20_to_0);
    }

    #[test]
    fn zero_mounting_is_best_among_unstretched_levers() {
        for p in [KNEE_EXO_DEFAULT_PRESSURE, 550e3] {
            let s = knee_exo_study(p).unwrap();
            let angles: Vec<f64> = s.by_angle.iter().map(|c| lever_params(c).1).collect();
            assert_eq!(angles.len(), 7);
            for (i, (c, a)) in s.by_angle.iter().zip(&angles).enumerate() {
                assert_relative_eq!(*a, -30.0 + 15.0 * i as f64, epsilon = 1e-12);
                // α < 0 stretches the chain near 90°; α ≥ 0 never does.
                assert_eq!(c.keeps_muscle_unstretched(), *a >= -1e-9, "{}", c.label);
            }
            // Among α ≥ 0 the mean falls with α, so 0° is best (the thesis' Fig. 6.4a finding) ...
            let feasible: Vec<&ExoCurve> = s.by_angle.iter().filter(|c| c.keeps_muscle_unstretched()).collect();
            for w in feasible.windows(2) {
                assert!(w[1].mean_torque_20_to_0 < w[0].mean_torque_20_to_0);
            }
            // ... and the peak moves toward larger flexion with α (it sits near q = α + 20°).
            for w in feasible.windows(2) {
                assert!(w[1].peak_flexion_deg > w[0].peak_flexion_deg);
            }
            // The fine search agrees: the best unstretched lever is mounted at 0°.
            assert_eq!(lever_params(&s.best).1, 0.0, "{}", s.best.label);
            // Deviation from the thesis: letting the chain stretch, a 5 cm lever does better
            // a little below 0° (−15° beats 0° in the Fig. 6.4a family, by a few per cent).
            let minus15 = &s.by_angle[1];
            assert!(minus15.mean_torque_20_to_0 > s.by_angle[2].mean_torque_20_to_0);
            assert!(minus15.mean_torque_20_to_0 < 1.1 * s.by_angle[2].mean_torque_20_to_0);
            assert!(!s.best_unconstrained.keeps_muscle_unstretched());
            assert!(s.best_unconstrained.mean_torque_20_to_0 > s.best.mean_torque_20_to_0);
        }
    }

    #[test]
    fn five_cm_lever_angle_optimum_with_stretch_allowed_is_slightly_negative() {
        let chain = knee_exo_chain();
        let means: Vec<(f64, f64)> = (-40..=40)
            .map(|a| {
                let a = a as f64;
                let c = curve_with_chain(&ExoTransmission::lever(0.05, a.to_radians()), &chain, 550e3, 181).unwrap();
                (a, c.mean_torque_20_to_0)
            })
            .collect();
        let (best_a, _) = means
            .iter()
            .copied()
            .fold((0.0, f64::MIN), |b, m| if m.1 > b.1 { m } else { b });
        assert!((-20.0..=-5.0).contains(&best_a), "best angle {best_a}");
    }

    #[test]
    fn longer_levers_raise_and_delay_the_peak() {
        for p in [KNEE_EXO_DEFAULT_PRESSURE, 550e3] {
            let s = knee_exo_study(p).unwrap();
            let lengths: Vec<f64> = s.by_length.iter().map(|c| lever_params(c).0).collect();
            assert_eq!(lengths.len(), 6);
            for (i, b) in lengths.iter().enumerate() {
                assert_relative_eq!(*b, 0.02 + 0.01 * i as f64, epsilon = 1e-15);
            }
            for w in s.by_length.windows(2) {
                // Thesis Fig. 6.4b: the peak rises and shifts toward larger flexion.
                assert!(w[1].peak_torque > w[0].peak_torque);
                assert!(w[1].peak_flexion_deg > w[0].peak_flexion_deg);
                // Deviation: the 20°–0° mean still rises up to 7 cm (thesis: best at 4–5 cm).
                assert!(w[1].mean_torque_20_to_0 > w[0].mean_torque_20_to_0);
            }
            // The fine search puts the length optimum at ≈ 8 cm, inside its grid.
            let (b, _) = lever_params(&s.best);
            assert!((0.07..=0.09).contains(&b), "best length {b}");
        }
    }

    #[test]
    fn shape_is_pressure_independent_above_the_free_contraction_peak() {
        let a = exo_torque_curve(&ExoTransmission::lever(0.06, 0.1), 350e3, 91).unwrap();
        let b = exo_torque_curve(&ExoTransmission::lever(0.06, 0.1), 700e3, 91).unwrap();
        for (ta, tb) in a.torque.iter().zip(&b.torque) {
            assert_relative_eq!(2.0 * ta, *tb, max_relative = 1e-12, epsilon = 1e-12);
        }
        assert_eq!(a.peak_flexion_deg, b.peak_flexion_deg);
    }

    #[test]
    fn default_pressure_meets_the_thesis_target_with_the_thesis_design() {
        let design = ExoTransmission::lever(0.05, 0.0);
        let c = exo_torque_curve(&design, KNEE_EXO_DEFAULT_PRESSURE, KNEE_EXO_STUDY_POINTS).unwrap();
        assert!(
            (15.0..=20.0).contains(&c.mean_torque_20_to_0),
            "{}",
            c.mean_torque_20_to_0
        );
        let p = knee_exo_pressure_for_mean_torque(&design, 17.5).unwrap();
        let at = exo_torque_curve(&design, p, KNEE_EXO_STUDY_POINTS).unwrap();
        assert_relative_eq!(at.mean_torque_20_to_0, 17.5, max_relative = 1e-9);
        assert!(p > 120e3 && p < 170e3, "{p}");
        assert!(knee_exo_pressure_for_mean_torque(&design, 0.0).is_err());
    }

    #[test]
    fn invalid_inputs_are_rejected() {
        let t = ExoTransmission::pulley(0.05);
        assert!(matches!(
            exo_torque_curve(&t, -1.0, 10),
            Err(TransmissionError::Parameter {
                name: "exoskeleton muscle gauge pressure",
                ..
            })
        ));
        assert!(exo_torque_curve(&t, f64::NAN, 10).is_err());
        assert!(matches!(
            exo_torque_curve(&t, 1e5, 1),
            Err(TransmissionError::Parameter {
                name: "exoskeleton curve points",
                ..
            })
        ));
        assert!(matches!(
            exo_torque_curve(&ExoTransmission::pulley(0.0), 1e5, 10),
            Err(TransmissionError::Parameter {
                name: "pulley radius",
                ..
            })
        ));
        let long = ExoTransmission::Lever {
            length: 0.05,
            mounting_angle: 0.0,
            anchor_distance: 0.04,
        };
        assert!(matches!(
            exo_torque_curve(&long, 1e5, 10),
            Err(TransmissionError::AnchorWithinLever { .. })
        ));
        assert!(knee_exo_study(-5.0).is_err());
        // Zero pressure: no force, no torque.
        let c = exo_torque_curve(&ExoTransmission::lever(0.05, 0.0), 0.0, 10).unwrap();
        assert!(c.torque.iter().all(|&t| t == 0.0));
    }

    #[test]
    fn lever_default_anchor_and_labels() {
        let ExoTransmission::Lever { anchor_distance, .. } = ExoTransmission::lever(0.05, 0.0) else {
            panic!()
        };
        assert_eq!(anchor_distance, 0.3);
        assert_eq!(
            ExoTransmission::lever(0.05, 0.0).build().unwrap(),
            Lever::knee_exoskeleton().into()
        );
        assert_eq!(ExoTransmission::lever(0.05, 0.0).label(), "lever b = 5.0 cm, α = 0.0°");
        assert_eq!(ExoTransmission::pulley(0.05).label(), "pulley r = 5.0 cm");
    }
}
