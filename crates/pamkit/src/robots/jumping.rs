//! The planar two-legged jumping robot of thesis ch. 5 (Fig. 5.1, Table 5.1, Eq. 5.1).
//!
//! Five 0.55 m links (shank_r, thigh_r, torso, thigh_l, shank_l) joined by the
//! revolute joints knee_r, hip_r, hip_l, knee_l; each foot is pinned to the ground
//! while in contact. Standing, the torso is level at 1.1 m with the feet 0.55 m apart.

use crate::description::{DescriptionError, parse_sdf, parse_urdf};
use crate::multibody::{Configuration, Model, Workspace, ground_anchors, place_on_anchors};

/// The robot as SDF 1.6 (the format of thesis Appendix A).
pub const SDF: &str = include_str!("../../../../models/jumping_robot.sdf");
/// The same robot as URDF.
pub const URDF: &str = include_str!("../../../../models/jumping_robot.urdf");
/// File name reported in errors and listings for the embedded SDF.
pub const SDF_NAME: &str = "models/jumping_robot.sdf (built in)";
/// Length of every link, m (thesis §5 platform description).
pub const LINK_LENGTH: f64 = 0.55;

/// The built-in robot, loaded from the embedded SDF.
pub fn model() -> Result<Model, DescriptionError> {
    parse_sdf(SDF, SDF_NAME)
}

/// The built-in robot, loaded from the embedded URDF.
pub fn model_from_urdf() -> Result<Model, DescriptionError> {
    parse_urdf(URDF, "models/jumping_robot.urdf (built in)")
}

/// Why a crouch pose cannot be built for a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CrouchError {
    /// The model lacks a joint the crouch needs.
    #[error("a crouch needs the joints knee_r, hip_r, hip_l, knee_l; this model has no joint \"{0}\"")]
    MissingJoint(&'static str),
    /// The model lacks a foot contact.
    #[error("a crouch needs the contacts foot_r and foot_l; this model has no contact \"{0}\"")]
    MissingContact(&'static str),
    /// The angle is outside (−90°, 90°).
    #[error("crouch angle {0:.1}° must lie strictly between −90° and 90°")]
    BadAngle(f64),
}

/// The symmetric crouch θ: each shank tilted θ from vertical with the knees outward,
/// knee = 2θ, hip = −θ, torso level above the feet at `2·0.55·cos θ`.
///
/// ```
/// use pamkit::multibody::{Workspace, forward_kinematics};
/// use pamkit::robots::jumping;
/// let model = jumping::model().unwrap();
/// let mut ws = Workspace::new(&model);
/// let q = jumping::crouch(&model, &mut ws, 60f64.to_radians()).unwrap();
/// forward_kinematics(&model, &mut ws, &q);
/// let torso_height = ws.pose[model.link_index("torso").unwrap()].trans.z;
/// assert!((torso_height - 2.0 * 0.55 * 0.5).abs() < 1e-12);
/// ```
pub fn crouch(model: &Model, ws: &mut Workspace, theta: f64) -> Result<Configuration, CrouchError> {
    if theta.is_nan() || theta.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(CrouchError::BadAngle(theta.to_degrees()));
    }
    let mut config = model.neutral();
    for (name, angle) in [
        ("knee_r", 2.0 * theta),
        ("hip_r", -theta),
        ("hip_l", -theta),
        ("knee_l", 2.0 * theta),
    ] {
        let j = model.joint_index(name).ok_or(CrouchError::MissingJoint(name))?;
        if let Some(k) = model.q_index[j] {
            config.q[k] = angle;
        }
    }
    let feet = feet(model)?;
    let anchors = ground_anchors(model, ws);
    place_on_anchors(model, ws, &mut config, &feet, &anchors);
    Ok(config)
}

/// Indices of the contacts foot_r and foot_l.
pub fn feet(model: &Model) -> Result<[usize; 2], CrouchError> {
    let r = model
        .contact_index("foot_r")
        .ok_or(CrouchError::MissingContact("foot_r"))?;
    let l = model
        .contact_index("foot_l")
        .ok_or(CrouchError::MissingContact("foot_l"))?;
    Ok([r, l])
}
