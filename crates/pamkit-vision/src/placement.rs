//! Where a camera stands in the robot's world frame: its optical centre, a point on its optical
//! axis and which way is up (all in metres, world frame). The `[placement]` table of a camera
//! TOML; `pamkit video kinematics` starts from it and refines it.

use crate::camera::Pose;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// The default up direction: world +z.
fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// A camera's placement in the world (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// The optical centre, world frame (m).
    pub position_m: [f64; 3],
    /// A point the optical axis passes through, world frame (m).
    pub look_at_m: [f64; 3],
    /// The world direction that appears upward in the image (default +z).
    #[serde(default = "default_up")]
    pub up: [f64; 3],
}

impl Placement {
    /// The world-to-camera pose: camera z along the view, x to the image's right, y down.
    pub fn pose(&self) -> Result<Pose, String> {
        let p = Vector3::from(self.position_m);
        let at = Vector3::from(self.look_at_m);
        let up = Vector3::from(self.up);
        if !(p.iter().chain(at.iter()).chain(up.iter()).all(|x| x.is_finite())) {
            return Err("placement: every coordinate must be a finite number (m)".into());
        }
        let forward = at - p;
        if forward.norm() < 1e-6 {
            return Err(format!(
                "placement: look_at_m {:?} is the camera's own position: expected a point at least 1 µm away",
                self.look_at_m
            ));
        }
        let z = forward.normalize();
        let x = z.cross(&up);
        if x.norm() < 1e-6 * up.norm().max(1e-300) || up.norm() == 0.0 {
            return Err(format!(
                "placement: up {:?} is parallel to the view direction: expected a direction across it",
                self.up
            ));
        }
        let x = x.normalize();
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]));
        Ok(Pose {
            rotation: r,
            translation: -(r * p),
        })
    }

    /// The placement of a world-to-camera pose (looking 1 m along its axis, its image up as up).
    pub fn of_pose(pose: &Pose) -> Placement {
        let rt = pose.rotation.inverse();
        let c = -(rt * pose.translation);
        let z = rt * Vector3::z();
        let up = -(rt * Vector3::y());
        let at = c + z;
        Placement {
            position_m: [c.x, c.y, c.z],
            look_at_m: [at.x, at.y, at.z],
            up: [up.x, up.y, up.z],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_in_front_of_the_x_z_plane_sees_x_to_the_right_and_z_up() {
        let pl = Placement {
            position_m: [0.0, -2.0, 0.8],
            look_at_m: [0.0, 0.0, 0.8],
            up: [0.0, 0.0, 1.0],
        };
        let pose = pl.pose().unwrap();
        // The look-at point is straight ahead, 2 m deep.
        let c = pose.transform(&Vector3::new(0.0, 0.0, 0.8));
        assert!((c - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-12);
        // World +x is image right (+x), world +z is image up (−y).
        let r = pose.transform(&Vector3::new(1.0, 0.0, 0.8)) - c;
        let u = pose.transform(&Vector3::new(0.0, 0.0, 1.8)) - c;
        assert!((r - Vector3::x()).norm() < 1e-12 && (u + Vector3::y()).norm() < 1e-12);
        // And back.
        let again = Placement::of_pose(&pose).pose().unwrap();
        assert!((again.rotation.matrix() - pose.rotation.matrix()).norm() < 1e-12);
        assert!((again.translation - pose.translation).norm() < 1e-12);
    }

    #[test]
    fn degenerate_placements_are_refused_with_the_reason() {
        let same = Placement {
            position_m: [1.0, 2.0, 3.0],
            look_at_m: [1.0, 2.0, 3.0],
            up: [0.0, 0.0, 1.0],
        };
        assert!(same.pose().unwrap_err().contains("own position"));
        let along = Placement {
            position_m: [0.0, 0.0, 0.0],
            look_at_m: [0.0, 0.0, 2.0],
            up: [0.0, 0.0, 1.0],
        };
        assert!(along.pose().unwrap_err().contains("parallel"));
        let nan = Placement {
            position_m: [f64::NAN, 0.0, 0.0],
            ..along
        };
        assert!(nan.pose().unwrap_err().contains("finite"));
    }
}
