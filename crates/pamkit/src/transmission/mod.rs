//! How a muscle's pull becomes joint torque, and how joint rotation changes the muscle path
//! (thesis §5.1.4, §6.1 and §6.2.1): pulley, linear cam, lever arm, and the joint's own
//! damping, antagonistic spring and stop.
//!
//! # Sign convention (every transmission)
//!
//! ```text
//!   A o---------- muscle + series tendon, tension F ---------->( O )  pulley / cam / lever,
//!   anchor on one link                                                 turning with the other
//!
//!   θ > 0 : the path from A to the tendon's attachment is longer than at θ = 0 (muscle stretched)
//!   θ < 0 : the way the muscle pulls the joint:  τ_muscle = −a(θ)·F
//! ```
//!
//! - `θ` (rad) is measured from the **attach pose**: at θ = 0 the muscle is attached taut at zero
//!   contraction. Positive θ is the direction that stretches the muscle (e.g. knee flexion for a
//!   knee extensor), so the working range of a contracting muscle is θ ≤ 0.
//! - [`TransmissionState::displacement`] is `L(θ) − L(0)` (m): how much the path has lengthened.
//!   Path = muscle + series tendon, so with muscle contraction `c` (shortening, m) and tendon
//!   stretch `Δs` (m), `displacement(θ) = Δs − c` — thesis Eq. 5.17 with `r·Δθ` generalised.
//! - [`TransmissionState::moment_arm`] `a(θ) = d displacement / dθ` (m), by virtual work for an
//!   inextensible path; it equals the perpendicular distance from the joint centre to the
//!   free muscle line. A muscle of tension `F` applies the joint torque `τ = −a·F` (N·m), i.e.
//!   toward negative θ. `a ≥ 0` in the normal working range; it turns negative only past a dead
//!   point where the muscle line crosses the joint centre (e.g. a lever rotated beyond it).
//!
//! Every model here is a value type validated by its constructor (a [`TransmissionError`] names
//! the parameter, its value and what was expected); evaluating a state never allocates or panics.

mod cam;
mod joint_loads;
mod joint_stop;
mod lever;
mod pulley;

pub use cam::{CamContact, ContactKind, LinearCam, cam_profile_length};
pub use joint_loads::{JointLoads, TorquePartials};
pub use joint_stop::JointStop;
pub use lever::Lever;
pub use pulley::Pulley;

/// Kinematic state of a transmission at joint angle θ (measured from the attach pose).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TransmissionState {
    /// Moment arm `a = d displacement/dθ`, m: the signed perpendicular distance from the joint
    /// centre to the free muscle line (≥ 0 in the working range; see the module doc).
    pub moment_arm: f64,
    /// `d a / dθ`, m/rad: needed for the torque's angle derivative.
    pub d_moment_arm: f64,
    /// Path lengthening since θ = 0, m (`L(θ) − L(0)`; equals `Δs − c`, thesis Eq. 5.17).
    pub displacement: f64,
}

/// Any of the transmissions, for code that holds one per joint.
///
/// ```
/// use pamkit::transmission::{JointLoads, LinearCam, Pulley, Transmission};
/// // The thesis' optimal knee cam (Table 6.1) on a 0.55 m link, and a 4.5 cm pulley (Fig. 6.15).
/// let cam: Transmission = LinearCam::new(0.013, 0.038, 0.55)?.into();
/// let pulley: Transmission = Pulley::new(0.045)?.into();
/// let (start, later) = (cam.state(0.0), cam.state(-0.5));
/// assert!(later.moment_arm > start.moment_arm); // the cam's moment arm grows as it unwinds
/// assert!(later.displacement < 0.0); // the muscle path has shortened
/// assert!((pulley.state(-0.5).displacement + 0.0225).abs() < 1e-12);
/// // 200 N of muscle tension, the joint turning at −1 rad/s, with the thesis' 0.03 N·m·s/rad joint damping:
/// // On a knee extensor (stretch sign +1: it pulls toward negative joint angles) at q = 1.5 rad:
/// let loads = JointLoads::damping_only(0.03)?;
/// let tau = loads.torque(200.0, &later, 1.5, -1.0, 1.0);
/// assert!((tau - (-later.moment_arm * 200.0 + 0.03)).abs() < 1e-12);
/// # Ok::<(), pamkit::transmission::TransmissionError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Transmission {
    /// Constant radius (thesis §5.1.4).
    Pulley(Pulley),
    /// Linear-profile cam `r(φ) = r0 + m·φ` (thesis §6.2.1).
    Cam(LinearCam),
    /// Rigid lever on the driven link (thesis §6.1, the knee exoskeleton).
    Lever(Lever),
}

impl Transmission {
    /// Moment arm, its angle derivative and the path displacement at θ (rad, from the attach pose).
    pub fn state(&self, theta: f64) -> TransmissionState {
        match self {
            Transmission::Pulley(p) => p.state(theta),
            Transmission::Cam(c) => c.state(theta),
            Transmission::Lever(l) => l.state(theta),
        }
    }
}

impl From<Pulley> for Transmission {
    fn from(p: Pulley) -> Self {
        Transmission::Pulley(p)
    }
}

impl From<LinearCam> for Transmission {
    fn from(c: LinearCam) -> Self {
        Transmission::Cam(c)
    }
}

impl From<Lever> for Transmission {
    fn from(l: Lever) -> Self {
        Transmission::Lever(l)
    }
}

/// Why a transmission or joint-load parameter set was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransmissionError {
    /// A single parameter is out of its range (or not finite).
    #[error("{name} = {value} {unit} is invalid: expected {expected}")]
    Parameter {
        /// Parameter name as in the constructor, e.g. "pulley radius".
        name: &'static str,
        /// The rejected value, SI.
        value: f64,
        /// Its SI unit.
        unit: &'static str,
        /// What was expected, with units.
        expected: &'static str,
    },
    /// The linear cam has no positive radius anywhere on its profile range.
    #[error(
        "cam geometry does not exist: r0 = {r0} m with slope {slope} m/rad has no positive radius \
         on the profile φ ∈ [0, {profile_end:.3}] rad (expected r0 > 0, or r0 = 0 with slope > 0)"
    )]
    CamDoesNotExist {
        /// Initial radius r0, m.
        r0: f64,
        /// Profile slope m, m/rad.
        slope: f64,
        /// Requested profile end, rad.
        profile_end: f64,
    },
    /// The muscle anchor would lie on or inside the cam.
    #[error(
        "link length d = {link_length} m is invalid: expected more than the cam's largest radius \
         {max_radius} m (the muscle anchor must lie outside the cam)"
    )]
    AnchorInsideCam {
        /// Anchor distance d, m.
        link_length: f64,
        /// Largest radius on the cam's existing profile, m.
        max_radius: f64,
    },
    /// The lever tip could reach the muscle anchor.
    #[error(
        "anchor distance D = {anchor_distance} m is invalid: expected more than the lever length \
         b = {lever_length} m (the lever tip must never reach the muscle anchor)"
    )]
    AnchorWithinLever {
        /// Anchor distance D, m.
        anchor_distance: f64,
        /// Lever length b, m.
        lever_length: f64,
    },
}

/// Check that `value` is finite and `> 0`.
pub(crate) fn require_positive(name: &'static str, value: f64, unit: &'static str) -> Result<(), TransmissionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TransmissionError::Parameter {
            name,
            value,
            unit,
            expected: "a finite value > 0",
        })
    }
}

/// Check that `value` is finite and `≥ 0`.
pub(crate) fn require_non_negative(
    name: &'static str,
    value: f64,
    unit: &'static str,
) -> Result<(), TransmissionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(TransmissionError::Parameter {
            name,
            value,
            unit,
            expected: "a finite value ≥ 0",
        })
    }
}

/// Check that `value` is finite.
pub(crate) fn require_finite(name: &'static str, value: f64, unit: &'static str) -> Result<(), TransmissionError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TransmissionError::Parameter {
            name,
            value,
            unit,
            expected: "a finite value",
        })
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    use super::TransmissionState;

    /// Central finite difference of `f` at `x` with step `h`.
    pub fn central_difference(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    /// Assert d(displacement)/dθ = moment arm and d(moment arm)/dθ = d_moment_arm at θ.
    pub fn assert_virtual_work(state: impl Fn(f64) -> TransmissionState, theta: f64, what: &str) {
        let h = 1e-6;
        let s = state(theta);
        let fd_disp = central_difference(|t| state(t).displacement, theta, h);
        assert!(
            (fd_disp - s.moment_arm).abs() < 1e-8,
            "{what} θ = {theta}: d(displacement)/dθ = {fd_disp} but moment arm = {}",
            s.moment_arm
        );
        let fd_arm = central_difference(|t| state(t).moment_arm, theta, h);
        assert!(
            (fd_arm - s.d_moment_arm).abs() < 1e-6,
            "{what} θ = {theta}: d(moment arm)/dθ = {fd_arm} but d_moment_arm = {}",
            s.d_moment_arm
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enum_dispatches_to_each_transmission() {
        let p = Pulley::new(0.045).unwrap();
        let c = LinearCam::new(0.013, 0.038, 0.55).unwrap();
        let l = Lever::knee_exoskeleton();
        for theta in [-1.0, -0.3, 0.0, 0.2] {
            assert_eq!(Transmission::from(p.clone()).state(theta), p.state(theta));
            assert_eq!(Transmission::from(c.clone()).state(theta), c.state(theta));
            assert_eq!(Transmission::from(l.clone()).state(theta), l.state(theta));
        }
    }

    #[test]
    fn parameter_error_names_parameter_value_and_expectation() {
        let e = Pulley::new(-0.01).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("pulley radius"), "{msg}");
        assert!(msg.contains("-0.01 m"), "{msg}");
        assert!(msg.contains("> 0"), "{msg}");
    }
}
