//! Linear-profile cam `r(φ) = r0 + m·φ` (thesis §6.2.1, Eqs. 6.1–6.11): an angle-dependent
//! moment arm from the muscle's tangent point on the cam.
//!
//! # Geometry
//!
//! All points are in the thesis' link frame (Eq. 6.3): joint centre O at the origin, the muscle's
//! far end anchored on the link at A = (−d, 0), d the link length. The cam turns with the other
//! link; its profile point at parameter φ is `P(φ) = r(φ)·(sin(φ − β), cos(φ − β))`
//! (Eqs. 6.2–6.3), β the cam–link angle, so P moves clockwise as φ grows.
//!
//! ```text
//!                    P(φ*): the muscle leaves the cam, tangent to it
//!    A o-------------*-._
//!   (−d, 0)  muscle       `.     the tendon lies on the profile from P(φ*) clockwise
//!                   O      :     (increasing φ) to its attachment at P(φ_max)
//!                    `-._.-'
//!    increasing β turns the cam counter-clockwise: the tendon unwinds, the path shortens
//! ```
//!
//! The tendon is attached at the profile end `φ_max` and wraps back to the tangent point, so the
//! path is `L = l_muscle + (l_cam(φ_max) − l_cam(φ*))` and its change is `Δl_muscle − Δl_cam`
//! (Eq. 6.11, whose minus sign fixes this wrapping direction). Increasing β unwinds the cam, so
//! `β = β_attach − θ`, with `β_attach` the cam–link angle at which the muscle from A is tangent
//! to the cam at its profile start φ = 0 (the attach pose θ = 0). As the muscle contracts (θ < 0)
//! the tangent point moves from the radius r0 toward larger φ.
//!
//! # Profile range and clamping (Fig. 6.6)
//!
//! The profile is φ ∈ [0, φ_max], φ_max = the requested profile end (default π), shortened to
//! `−r0/m` when m < 0 so that the radius stays ≥ 0 (the cam then ends in a point at O). Where the
//! tangent point would precede the start (θ > 0: stretched past the attach pose) the muscle bends
//! over the profile start P(0); once the cam is fully unwound it runs straight to the attachment
//! P(φ_max). This is the thesis' clamp `φ → φ_min / φ_max` with the slope then taken from the
//! muscle line (Eq. 6.5's s_m). `a(θ)` is C¹ and the displacement C² across the clamps, because the
//! tangency makes `∂L/∂φ = 0` at the switch. The straight muscle segment is assumed not to hit
//! the cam elsewhere.
//!
//! # Tangency: Eq. 6.5 as printed, and what is solved here
//!
//! Eq. 6.5 equates the slopes `s_m = tan ψ_m`, `ψ_m = atan2(y, x + d)` (Eq. 6.7), and
//! `s_c = tan(λ + β − φ)` with `λ = atan(m/r)` (Eq. 6.6, where the thesis calls λ "θ"). It is
//! correct, but equal slopes fix the angles only modulo π: solved as printed it also accepts the
//! anti-parallel tangent (the muscle on the far side of the cam, `ψ_m = λ + β − φ ± π`), which for
//! a pulley-like cam lies inside [0, π] once the joint has turned more than `π − 2·asin(r/d)`, and
//! its slope form divides by `dx/dφ`, zero where the cam tangent is vertical. Here the angles
//! themselves are equated, `H(φ) = ψ_m − (λ + β − φ) = 0`, with β on the branch that makes H = 0
//! at the attach pose and λ = π/2 − atan2(r, m) (continuous at r = 0). At any root
//! `∂H/∂φ = 1 + m²/(r² + m²) ≥ 1` (the muscle direction is stationary there while the profile
//! tangent keeps turning the same way), so H crosses zero at most once: the tangent point is
//! unique. `H(0) > 0` means it would precede the profile (clamp to the start), `H(φ_max) < 0` that
//! the cam is fully unwound (clamp to the end); otherwise it is bracketed by the ends and found by
//! safeguarded Newton–bisection, with no allocation.
//!
//! The moment arm is `a = d·sin ψ_m` (Eq. 6.8), i.e. `a = d·y/l_muscle` — the perpendicular
//! distance from O to the muscle line — and, by the tangency, exactly `d displacement/dθ`. The
//! printed Eq. 6.9 for the wrap length is an antiderivative without its lower limit that divides
//! by m; see [`cam_profile_length`].

use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, PI};

use super::{TransmissionError, TransmissionState, require_finite, require_non_negative, require_positive};

/// Which constraint fixes the point where the muscle leaves the cam.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// The muscle is tangent to the profile (the solution of Eq. 6.5 lies inside the profile).
    Tangent,
    /// The tangent point would precede the profile start: clamped to φ = 0 (Fig. 6.6a).
    ProfileStart,
    /// The cam is fully unwound: clamped to φ = φ_max, the tendon attachment (Fig. 6.6b).
    ProfileEnd,
}

/// Where the muscle leaves the cam at one joint angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CamContact {
    /// Profile parameter of the leaving point, rad, in [0, φ_max].
    pub phi: f64,
    /// Cam–link angle β (thesis Eq. 6.3), rad: `β_attach − θ`.
    pub beta: f64,
    /// The leaving point in the link frame (joint at the origin, anchor at (−d, 0)), m.
    pub point: Vector2<f64>,
    /// Tangent, or clamped to an end of the profile.
    pub kind: ContactKind,
}

/// A cam with linear radius profile `r(φ) = r0 + m·φ` on φ ∈ [0, φ_max], the muscle anchored on
/// the link at distance d from the joint (thesis §6.2.1; geometry and conventions in the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearCam {
    r0: f64,
    slope: f64,
    link_length: f64,
    phi_max: f64,
    max_radius: f64,
    beta_attach: f64,
    attach_length: f64,
}

impl LinearCam {
    /// A cam with initial radius `r0` (m, ≥ 0), slope `slope` (m/rad) and the muscle anchored
    /// at `link_length` (m) from the joint; the profile spans φ ∈ [0, π] (shortened if m < 0).
    pub fn new(r0: f64, slope: f64, link_length: f64) -> Result<Self, TransmissionError> {
        Self::with_profile_end(r0, slope, link_length, PI)
    }

    /// As [`LinearCam::new`] with the profile ending at `profile_end` (rad, in (0, π]: at most the
    /// half turn of Fig. 6.5, which with the unwinding rate of a growing spiral covers more than
    /// the jumping robot's and the exoskeleton's joint ranges).
    ///
    /// Errors: non-finite values, `r0 < 0`, `link_length ≤ 0`, `profile_end ∉ (0, π]`, no
    /// positive radius on the profile (r0 = 0 with m ≤ 0), or `link_length` not larger than the
    /// cam's largest radius (the anchor would lie inside the cam).
    pub fn with_profile_end(
        r0: f64,
        slope: f64,
        link_length: f64,
        profile_end: f64,
    ) -> Result<Self, TransmissionError> {
        require_non_negative("cam initial radius r0", r0, "m")?;
        require_finite("cam slope m", slope, "m/rad")?;
        require_positive("cam link length d", link_length, "m")?;
        if !(profile_end > 0.0 && profile_end <= PI) {
            return Err(TransmissionError::Parameter {
                name: "cam profile end",
                value: profile_end,
                unit: "rad",
                expected: "a value in (0, π] rad",
            });
        }
        let phi_max = if slope < 0.0 {
            profile_end.min(-r0 / slope)
        } else {
            profile_end
        };
        let max_radius = r0.max(r0 + slope * phi_max);
        if !(phi_max > 0.0 && max_radius > 0.0) {
            return Err(TransmissionError::CamDoesNotExist { r0, slope, profile_end });
        }
        if link_length <= max_radius {
            return Err(TransmissionError::AnchorInsideCam {
                link_length,
                max_radius,
            });
        }
        let (beta, attach_length) = attach_pose(r0, slope, link_length);
        let mut cam = Self {
            r0,
            slope,
            link_length,
            phi_max,
            max_radius,
            beta_attach: beta,
            attach_length,
        };
        // Move β by the multiple of 2π that makes the tangency residual H exactly 0 (not 2πk) at θ = 0.
        cam.beta_attach = cam.muscle_angle(0.0, beta) - cam.tangent_offset(0.0);
        Ok(cam)
    }

    /// Initial radius r0, m.
    pub fn initial_radius(&self) -> f64 {
        self.r0
    }

    /// Profile slope m, m/rad.
    pub fn slope(&self) -> f64 {
        self.slope
    }

    /// Anchor distance d from the joint (the link length), m.
    pub fn link_length(&self) -> f64 {
        self.link_length
    }

    /// End of the existing profile, rad (the requested end, or where the radius reaches 0).
    pub fn phi_max(&self) -> f64 {
        self.phi_max
    }

    /// Largest radius on the profile, m.
    pub fn max_radius(&self) -> f64 {
        self.max_radius
    }

    /// Cam–link angle β at the attach pose θ = 0, rad.
    pub fn beta_attach(&self) -> f64 {
        self.beta_attach
    }

    /// Free muscle length at the attach pose θ = 0, m (the displacement's reference).
    pub(crate) fn attach_length(&self) -> f64 {
        self.attach_length
    }

    /// Cam radius at profile parameter φ (rad), m, never negative. Thesis Eq. 6.1.
    pub fn radius(&self, phi: f64) -> f64 {
        let r = self.r0 + self.slope * phi;
        if r > 0.0 { r } else { 0.0 }
    }

    /// Where the muscle leaves the cam at θ (rad, from the attach pose). Thesis Eqs. 6.2–6.7, Fig. 6.6.
    pub fn contact(&self, theta: f64) -> CamContact {
        let beta = self.beta_attach - theta;
        let (phi, kind) = self.leaving_parameter(beta);
        CamContact {
            phi,
            beta,
            point: self.profile_point(phi, beta),
            kind,
        }
    }

    /// Moment arm, its derivative and the muscle displacement at θ (rad, from the attach pose).
    /// Thesis Eqs. 6.7–6.11.
    pub fn state(&self, theta: f64) -> TransmissionState {
        let contact = self.contact(theta);
        let d = self.link_length;
        let (x, y) = (contact.point.x, contact.point.y);
        let l = ((x + d) * (x + d) + y * y).sqrt();
        // a = d·sin ψ_m with ψ_m = atan2(y, x + d) (Eqs. 6.7–6.8). The leaving point moves along
        // the muscle line to first order, so da/dθ is taken with φ held: ∂(x, y)/∂θ = (y, −x).
        let moment_arm = d * y / l;
        let d_moment_arm = -d * (x * l * l + d * y * y) / (l * l * l);
        let displacement = (l - self.attach_length) - cam_profile_length(self.r0, self.slope, contact.phi);
        TransmissionState {
            moment_arm,
            d_moment_arm,
            displacement,
        }
    }

    /// Profile point at φ in the link frame for cam angle β, m. Thesis Eq. 6.3.
    fn profile_point(&self, phi: f64, beta: f64) -> Vector2<f64> {
        let r = self.radius(phi);
        let (s, c) = (phi - beta).sin_cos();
        Vector2::new(r * s, r * c)
    }

    /// Direction angle ψ_m of the muscle from A to P(φ), rad, in (−π/2, π/2) since d > r. Eq. 6.7.
    fn muscle_angle(&self, phi: f64, beta: f64) -> f64 {
        let p = self.profile_point(phi, beta);
        p.y.atan2(p.x + self.link_length)
    }

    /// λ = atan(m/r): the profile tangent's tilt from the perpendicular to the radius, rad
    /// (the θ of Eq. 6.6), as atan2 so that it stays continuous at r = 0.
    fn tangent_offset(&self, phi: f64) -> f64 {
        self.slope.atan2(self.radius(phi))
    }

    /// Tangency residual `H(φ) = ψ_m − (λ + β − φ)` (Eqs. 6.5–6.7 as angles) and `dH/dφ`.
    fn tangency(&self, phi: f64, beta: f64) -> (f64, f64) {
        let (d, m) = (self.link_length, self.slope);
        let r = self.radius(phi);
        let (s, c) = (phi - beta).sin_cos();
        let (x, y) = (r * s, r * c);
        // ψ_m ∈ (−π/2, π/2) (x + d > 0) and λ = atan2(m, r) ∈ [−π/2, π/2] (r ≥ 0), so their
        // difference lies in (−π, π) and is one atan2 of the rotated vector.
        let h = (y * r - (x + d) * m).atan2((x + d) * r + y * m) - beta + phi;
        // dψ_m/dφ = −G/l² with G = y·x' − (x + d)·y' (Eq. 6.5 with denominators cleared).
        let g = r * r + d * r * s - m * d * c;
        let l2 = (x + d) * (x + d) + y * y;
        let dh = -g / l2 + 1.0 + m * m / (r * r + m * m);
        (h, dh)
    }

    /// Profile parameter where the muscle leaves the cam at cam angle β, and how it was fixed.
    ///
    /// Safeguarded Newton–bisection on H over [0, φ_max], started by a Newton step from φ = 0; the
    /// sign of H at φ_max is looked up only when an iterate would leave the bracket. Stops once a
    /// Newton step is below 1e-9 rad: convergence is quadratic there, so φ is then at machine
    /// precision (and a, L are stationary in φ at the root anyway).
    fn leaving_parameter(&self, beta: f64) -> (f64, ContactKind) {
        let (h0, _) = self.tangency(0.0, beta);
        if h0 > 0.0 {
            return (0.0, ContactKind::ProfileStart);
        }
        if h0 == 0.0 {
            return (0.0, ContactKind::Tangent);
        }
        let (mut lo, mut hi) = (0.0, self.phi_max);
        let mut hi_known = false;
        // First guess: ∂H/∂φ at the root, 1 + m²/(r² + m²), with r0 (exact for a distant anchor).
        let m2 = self.slope * self.slope;
        let mut x = -h0 / (1.0 + m2 / (self.r0 * self.r0 + m2));
        for _ in 0..100 {
            if !(x > lo && x < hi) {
                if !hi_known {
                    let (h_end, _) = self.tangency(self.phi_max, beta);
                    if h_end <= 0.0 || h_end.is_nan() {
                        // H(φ_max) < 0: fully unwound (= 0: tangent exactly at the end; NaN: NaN in)
                        let kind = if h_end == 0.0 {
                            ContactKind::Tangent
                        } else {
                            ContactKind::ProfileEnd
                        };
                        return (self.phi_max, kind);
                    }
                    hi_known = true;
                }
                x = 0.5 * (lo + hi);
            }
            let (h, dh) = self.tangency(x, beta);
            if h == 0.0 {
                break;
            }
            if h < 0.0 {
                lo = x;
            } else {
                (hi, hi_known) = (x, true);
            }
            let newton = x - h / dh;
            if (newton - x).abs() <= 1e-9 && newton > lo && newton < hi {
                x = newton;
                break;
            }
            if hi - lo <= 1e-13 {
                break;
            }
            x = newton;
        }
        (x, ContactKind::Tangent)
    }
}

/// Cam–link angle (modulo 2π) at which the muscle from A = (−d, 0) is tangent at φ = 0, and the
/// free muscle length there, m.
fn attach_pose(r0: f64, m: f64, d: f64) -> (f64, f64) {
    // In the local basis (radial e_r, tangential e_φ along increasing φ) at P(0) the unit tangent
    // is (m, r0)/n; A = P − s·t with s > 0 and |A| = d.
    let n = r0.hypot(m);
    let pt = r0 * m / n;
    let q = (pt * pt + (d - r0) * (d + r0)).sqrt();
    let s = if pt >= 0.0 {
        pt + q
    } else {
        (d - r0) * (d + r0) / (q - pt)
    };
    let a_r = r0 - s * m / n;
    let a_phi = -s * r0 / n;
    // A sits δ clockwise from e_r; the link frame puts it at −π/2 clockwise from +y, so
    // φ − β = −π/2 − δ at φ = 0.
    let delta = a_phi.atan2(a_r);
    (FRAC_PI_2 + delta, s)
}

/// Length along the profile `r = r0 + m·φ'` from φ' = 0 to φ (rad), m: `∫₀^φ √(r² + m²) dφ'`.
/// Thesis Eq. 6.9, corrected.
///
/// As printed, Eq. 6.9 is the antiderivative `m·ln(r + √(r² + m²))/2 + r·√(r² + m²)/(2m)` with
/// the lower limit (its value at φ = 0) left out: harmless in the differences of Eq. 6.11, but
/// not zero at φ = 0 and singular as m → 0 (the pulley). This form is the same integral written
/// without cancellation; it tends to `r0·φ` as m → 0. Requires r ≥ 0 on [0, φ] (every
/// [`LinearCam`] profile satisfies this).
pub fn cam_profile_length(r0: f64, slope: f64, phi: f64) -> f64 {
    let m = slope;
    if phi == 0.0 {
        return 0.0;
    }
    if m == 0.0 {
        return r0 * phi;
    }
    let (u0, u1) = (r0, r0 + m * phi);
    let (s0, s1) = ((u0 * u0 + m * m).sqrt(), (u1 * u1 + m * m).sqrt());
    // (u1·S1 − u0·S0)/(2m) and (m/2)·(asinh(u1/|m|) − asinh(u0/|m|)), with u1 − u0 = m·φ divided out.
    let sum = u0 + u1;
    let first = phi * sum * (u0 * u0 + u1 * u1 + m * m) / (2.0 * (u1 * s1 + u0 * s0));
    let second = 0.5 * m * (m * phi * sum / (u1 * s0 + u0 * s1)).asinh();
    first + second
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transmission::Pulley;
    use crate::transmission::test_support::assert_virtual_work;
    use proptest::prelude::*;

    const D: f64 = 0.55;

    /// Thesis Eq. 6.9 exactly as printed.
    fn eq_6_9_as_printed(r0: f64, m: f64, phi: f64) -> f64 {
        let r = r0 + m * phi;
        let root = (r * r + m * m).sqrt();
        m * (r0 + root + m * phi).ln() / 2.0 + r * root / (2.0 * m)
    }

    /// Composite Simpson integral of √(r² + m²) over [0, φ].
    fn arc_by_quadrature(r0: f64, m: f64, phi: f64) -> f64 {
        let n = 2000;
        let h = phi / n as f64;
        let f = |t: f64| (r0 + m * t).hypot(m);
        let mut sum = f(0.0) + f(phi);
        for i in 1..n {
            sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    /// The thesis design space (§6.3.2): r0 ∈ [0, 8] cm, m ∈ [−8, 8] cm/rad, where a cam exists.
    fn design_grid() -> Vec<LinearCam> {
        let mut cams = Vec::new();
        for i in 0..=8 {
            for j in -8..=8 {
                if let Ok(cam) = LinearCam::new(0.01 * i as f64, 0.01 * j as f64, D) {
                    cams.push(cam);
                }
            }
        }
        cams
    }

    /// θ samples covering the attach side, the whole profile and past its end.
    fn theta_grid(cam: &LinearCam) -> impl Iterator<Item = f64> + '_ {
        (0..=80).map(move |k| 0.4 - (cam.phi_max() + PI + 0.4) * k as f64 / 80.0)
    }

    #[test]
    fn profile_length_matches_numerical_integration() {
        for r0 in [0.0f64, 0.013, 0.05, 0.08] {
            for m in [-0.08, -0.03, -0.001, 1e-7, 0.004, 0.038, 0.08] {
                let phi_end = if m < 0.0 { (-r0 / m).min(PI) } else { PI };
                for k in 1..=10 {
                    let phi = phi_end * k as f64 / 10.0;
                    let exact = cam_profile_length(r0, m, phi);
                    let quad = arc_by_quadrature(r0, m, phi);
                    assert!((exact - quad).abs() < 1e-10, "r0 {r0} m {m} φ {phi}: {exact} vs {quad}");
                }
            }
        }
    }

    #[test]
    fn profile_length_tends_to_the_pulley_arc_as_slope_vanishes() {
        for m in [0.0, 1e-15, -1e-12, 1e-9, -1e-7] {
            // ∫ √(r² + m²) = r0·φ + m·φ²/2 + O(m²)
            let l = cam_profile_length(0.04, m, 2.0);
            assert!((l - (0.08 + 2.0 * m)).abs() < 1e-12, "m = {m}: {l}");
        }
        assert_eq!(cam_profile_length(0.04, 0.02, 0.0), 0.0);
    }

    #[test]
    fn printed_eq_6_9_is_an_antiderivative_missing_its_lower_limit() {
        for (r0, m) in [(0.013, 0.038), (0.0, 0.03), (0.05, -0.02), (0.08, 0.08)] {
            let printed_at_zero = eq_6_9_as_printed(r0, m, 0.0);
            assert!(printed_at_zero.abs() > 1e-4, "printed l_cam(0) = {printed_at_zero}");
            for phi in [0.3, 1.0, 2.0] {
                if r0 + m * phi < 0.0 {
                    continue;
                }
                let delta = eq_6_9_as_printed(r0, m, phi) - printed_at_zero;
                assert!((delta - cam_profile_length(r0, m, phi)).abs() < 1e-10);
            }
        }
        // Toward the pulley (m → 0) it cancels catastrophically, and at m = 0 it is undefined.
        let m = 1e-13;
        let printed = eq_6_9_as_printed(0.04, m, 2.0) - eq_6_9_as_printed(0.04, m, 0.0);
        let ours = cam_profile_length(0.04, m, 2.0);
        assert!((printed - ours).abs() > 1e-8, "printed {printed} vs {ours}");
        assert!(!(eq_6_9_as_printed(0.04, 0.0, 2.0) - eq_6_9_as_printed(0.04, 0.0, 0.0)).is_finite());
    }

    #[test]
    fn attach_pose_is_tangent_at_profile_start_with_zero_displacement() {
        for cam in design_grid() {
            let c = cam.contact(0.0);
            assert!(c.phi.abs() < 1e-9, "{cam:?}: φ(0) = {}", c.phi);
            assert!(cam.state(0.0).displacement.abs() < 1e-12);
            let (g, _) = cam.tangency(0.0, cam.beta_attach);
            assert!(g.abs() < 1e-12, "{cam:?}: G = {g}");
        }
    }

    #[test]
    fn zero_slope_cam_equals_pulley_over_its_profile() {
        for r in [0.01, 0.045, 0.08] {
            let cam = LinearCam::new(r, 0.0, D).unwrap();
            let pulley = Pulley::new(r).unwrap();
            for k in 0..=200 {
                let theta = -PI * k as f64 / 200.0;
                let (sc, sp) = (cam.state(theta), pulley.state(theta));
                assert!((sc.moment_arm - sp.moment_arm).abs() < 1e-9, "r {r} θ {theta}");
                assert!((sc.displacement - sp.displacement).abs() < 1e-9, "r {r} θ {theta}");
                assert!(sc.d_moment_arm.abs() < 1e-9);
            }
        }
    }

    #[test]
    fn displacement_derivative_is_moment_arm_over_the_design_space() {
        for cam in design_grid() {
            for theta in theta_grid(&cam) {
                assert_virtual_work(|t| cam.state(t), theta, &format!("{cam:?}"));
            }
        }
    }

    #[test]
    fn moment_arm_is_distance_from_joint_to_muscle_line() {
        for cam in design_grid() {
            for theta in theta_grid(&cam) {
                let c = cam.contact(theta);
                let anchor = Vector2::new(-D, 0.0);
                let dir = (c.point - anchor).normalize();
                // signed distance of O from the line A→P: (O − A) × dir
                let dist = (-anchor).perp(&dir);
                let a = cam.state(theta).moment_arm;
                assert!((a - dist).abs() < 1e-12, "{cam:?} θ {theta}: {a} vs {dist}");
                // Eqs. 6.5 (s_m), 6.7 and 6.8 as printed
                let (r, (sb, cb)) = (cam.radius(c.phi), (c.beta - c.phi).sin_cos());
                let s_m = -(r * cb) / (r * sb - D);
                assert!((a - D * s_m.atan().sin()).abs() < 1e-12);
                if c.kind == ContactKind::Tangent {
                    // the line is tangent to the profile there, running along +dP/dφ
                    let p = |phi: f64| {
                        let r = cam.radius(phi);
                        Vector2::new(r * (phi - c.beta).sin(), r * (phi - c.beta).cos())
                    };
                    let h = 1e-7;
                    let t = (p(c.phi + h) - p(c.phi - h)).normalize();
                    assert!(dir.perp(&t).abs() < 1e-6, "{cam:?} θ {theta}: not tangent");
                    assert!(dir.dot(&t) > 0.0, "{cam:?} θ {theta}: anti-parallel tangent");
                    // and its distance from O is the profile's pedal distance r²/√(r² + m²)
                    let r = cam.radius(c.phi);
                    let pedal = if r == 0.0 { 0.0 } else { r * r / r.hypot(cam.slope()) };
                    assert!((a - pedal).abs() < 1e-12, "{cam:?} θ {theta}: a = {a}, pedal {pedal}");
                }
            }
        }
    }

    #[test]
    fn moment_arm_is_continuous_across_the_profile_clamps() {
        for cam in design_grid() {
            let mut prev = cam.contact(0.6).kind;
            let mut switches = 0;
            let n = 4000;
            let span = cam.phi_max() + PI + 0.6;
            for k in 1..=n {
                let theta = 0.6 - span * k as f64 / n as f64;
                let kind = cam.contact(theta).kind;
                if kind != prev {
                    // bisect the switch and compare both sides
                    let (mut a, mut b) = (theta + span / n as f64, theta);
                    for _ in 0..60 {
                        let mid = 0.5 * (a + b);
                        if cam.contact(mid).kind == prev {
                            a = mid
                        } else {
                            b = mid
                        }
                    }
                    let eps = 1e-9;
                    let (s1, s2) = (cam.state(b - eps), cam.state(a + eps));
                    assert!(
                        (s1.moment_arm - s2.moment_arm).abs() < 1e-8,
                        "{cam:?} at θ {a}: a jumps"
                    );
                    assert!(
                        (s1.d_moment_arm - s2.d_moment_arm).abs() < 1e-6,
                        "{cam:?} at θ {a}: a' jumps"
                    );
                    assert!(
                        (s1.displacement - s2.displacement).abs() < 1e-9,
                        "{cam:?} at θ {a}: jump"
                    );
                    prev = kind;
                    switches += 1;
                }
            }
            assert_eq!(switches, 2, "{cam:?}: expected start clamp → tangent → end clamp");
        }
    }

    #[test]
    fn contraction_unwinds_the_cam() {
        for cam in design_grid() {
            let mut last = -1.0;
            for k in 0..=100 {
                let theta = -cam.phi_max() * 1.2 * k as f64 / 100.0;
                let phi = cam.contact(theta).phi;
                assert!(phi >= last - 1e-12, "{cam:?}: φ fell from {last} to {phi} at θ {theta}");
                last = phi;
            }
            assert_eq!(cam.contact(0.3).kind, ContactKind::ProfileStart);
            assert_eq!(cam.contact(-cam.phi_max() - PI).kind, ContactKind::ProfileEnd);
        }
    }

    #[test]
    fn anti_parallel_solution_of_printed_eq_6_5_is_rejected() {
        // A pulley-like cam turned 3.05 rad: besides the right tangent at φ = 3.05, the slopes of
        // Eq. 6.5 also agree at φ = 3.05 − (π − 2·asin(r/d)) ≈ 0.09, the muscle on the far side.
        let (r, theta) = (0.05, -3.05);
        let cam = LinearCam::new(r, 0.0, D).unwrap();
        let c = cam.contact(theta);
        assert_eq!(c.kind, ContactKind::Tangent);
        assert!((c.phi - 3.05).abs() < 1e-9);
        let slopes = |phi: f64| {
            let (s, co) = (c.beta - phi).sin_cos();
            let s_m = -(r * co) / (r * s - D);
            let s_c = (r * s) / (r * co); // m = 0
            (s_m, s_c)
        };
        for phi in [3.05, 3.05 - (PI - 2.0 * (r / D).asin())] {
            let (s_m, s_c) = slopes(phi);
            assert!((s_m - s_c).abs() < 1e-9, "φ {phi}: s_m {s_m} s_c {s_c}");
        }
        let (h_wrong, _) = cam.tangency(3.05 - (PI - 2.0 * (r / D).asin()), c.beta);
        assert!(
            (h_wrong.abs() - PI).abs() < 1e-9,
            "the angle residual tells them apart: {h_wrong}"
        );
    }

    #[test]
    fn thesis_optimal_cams_have_growing_moment_arm() {
        // Table 6.1: hip r0 = 0, m = 3 cm/rad; knee r0 = 1.3 cm, m = 3.8 cm/rad; 0.55 m links.
        for (r0, m) in [(0.0, 0.03), (0.013, 0.038)] {
            let cam = LinearCam::new(r0, m, D).unwrap();
            let a0 = cam.state(0.0).moment_arm;
            assert!(
                (a0 - r0 * r0 / r0.hypot(m)).abs() < 1e-12,
                "a(0) is the pedal distance at r0"
            );
            let mut last = a0;
            for k in 1..=30 {
                let a = cam.state(-0.1 * k as f64).moment_arm;
                assert!(a > last, "r0 {r0} m {m}: moment arm not increasing");
                last = a;
            }
        }
        assert!(LinearCam::new(0.0, 0.03, D).unwrap().state(0.0).moment_arm.abs() < 1e-12);
    }

    #[test]
    fn negative_slope_shortens_the_profile_to_positive_radius() {
        let cam = LinearCam::new(0.04, -0.08, D).unwrap();
        assert!((cam.phi_max() - 0.5).abs() < 1e-15);
        assert_eq!(cam.max_radius(), 0.04);
        let mut last = f64::INFINITY;
        for k in 0..=50 {
            let a = cam.state(-0.6 * k as f64 / 50.0).moment_arm;
            assert!(a <= last + 1e-15, "moment arm should shrink with the radius");
            last = a;
        }
        // fully unwound, the muscle runs to the cam's tip, which is at O
        assert_eq!(cam.contact(-1.0).kind, ContactKind::ProfileEnd);
        assert!(cam.state(-1.0).moment_arm.abs() < 1e-12);
    }

    #[test]
    fn invalid_cams_are_rejected() {
        let e = LinearCam::new(0.0, -0.02, D).unwrap_err();
        assert!(matches!(e, TransmissionError::CamDoesNotExist { .. }));
        let msg = e.to_string();
        assert!(
            msg.starts_with("cam geometry does not exist: r0 = 0 m with slope -0.02 m/rad"),
            "{msg}"
        );
        assert!(matches!(
            LinearCam::new(0.0, 0.0, D),
            Err(TransmissionError::CamDoesNotExist { .. })
        ));
        // r_max = 0.08 + 0.08·π ≈ 0.331 m > 0.3 m
        let e = LinearCam::new(0.08, 0.08, 0.3).unwrap_err();
        assert!(matches!(e, TransmissionError::AnchorInsideCam { .. }), "{e}");
        assert!(e.to_string().contains("d = 0.3 m"));
        assert!(matches!(
            LinearCam::new(0.05, 0.0, 0.05),
            Err(TransmissionError::AnchorInsideCam { .. })
        ));
        for (r0, m, d, name) in [
            (-0.01, 0.02, D, "cam initial radius r0"),
            (f64::NAN, 0.02, D, "cam initial radius r0"),
            (0.01, f64::INFINITY, D, "cam slope m"),
            (0.01, 0.02, 0.0, "cam link length d"),
            (0.01, 0.02, -0.5, "cam link length d"),
            (0.01, 0.02, f64::NAN, "cam link length d"),
        ] {
            match LinearCam::new(r0, m, d) {
                Err(TransmissionError::Parameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("expected a parameter error for {name}, got {other:?}"),
            }
        }
        for end in [0.0, -1.0, 4.0, f64::NAN] {
            assert!(matches!(
                LinearCam::with_profile_end(0.01, 0.02, D, end),
                Err(TransmissionError::Parameter {
                    name: "cam profile end",
                    ..
                })
            ));
        }
    }

    #[test]
    fn shorter_profile_end_clamps_earlier() {
        let cam = LinearCam::with_profile_end(0.02, 0.03, D, 1.0).unwrap();
        assert_eq!(cam.phi_max(), 1.0);
        assert_eq!(cam.contact(-1.4).kind, ContactKind::Tangent);
        assert_eq!(cam.contact(-1.8).kind, ContactKind::ProfileEnd);
        assert_virtual_work(|t| cam.state(t), -1.8, "short cam");
    }

    #[test]
    fn anchor_close_to_the_cam_still_satisfies_virtual_work() {
        for (r0, m) in [(0.05, 0.05), (0.0, 0.08), (0.08, -0.02), (0.03, 0.0)] {
            let r_max = LinearCam::new(r0, m, 10.0).unwrap().max_radius();
            let cam = LinearCam::new(r0, m, 1.02 * r_max).unwrap();
            for theta in theta_grid(&cam) {
                let s = cam.state(theta);
                assert!(s.moment_arm.is_finite() && s.displacement.is_finite());
                assert_virtual_work(|t| cam.state(t), theta, &format!("{cam:?}"));
            }
        }
    }

    proptest! {
        #[test]
        fn cam_virtual_work_holds_anywhere(
            r0 in 0.0..0.08f64, m in -0.08..0.08f64, stretch in 1.05..3.0f64, theta in -5.0..1.0f64,
        ) {
            if let Ok(probe) = LinearCam::new(r0, m, 10.0) {
                let cam = LinearCam::new(r0, m, stretch * probe.max_radius()).unwrap();
                assert_virtual_work(|t| cam.state(t), theta, &format!("{cam:?}"));
            }
        }

        #[test]
        fn cam_state_is_finite_and_bounded(r0 in 0.0..0.08f64, m in -0.08..0.08f64, theta in -4.0..1.0f64) {
            if let Ok(cam) = LinearCam::new(r0, m, D) {
                let s = cam.state(theta);
                prop_assert!(s.moment_arm.is_finite() && s.d_moment_arm.is_finite() && s.displacement.is_finite());
                prop_assert!(s.moment_arm.abs() <= cam.max_radius() + 1e-12);
                let c = cam.contact(theta);
                prop_assert!(c.phi >= 0.0 && c.phi <= cam.phi_max());
            }
        }
    }
}
