//! The robot's state as one flat vector for the integrators.
//!
//! Layout: root position (3, world, m) | root orientation quaternion (w, x, y, z) |
//! joint positions (nq) | velocity v (nv: root body twist, joint rates) | muscle air
//! masses (na, kg) | tank air mass (kg) | vented air mass (kg, the air let out to
//! atmosphere, so that tank + muscles + vented is conserved).

use crate::multibody::{Configuration, Model};
use crate::spatial::Pose;
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

/// Offsets of each part of the state vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of joint positions.
    pub nq: usize,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Number of muscles.
    pub na: usize,
}

impl StateLayout {
    /// Layout for a floating model with `na` muscles.
    pub fn new(model: &Model, na: usize) -> Self {
        Self {
            nq: model.nq,
            nv: model.nv,
            na,
        }
    }
    /// Start of the joint positions.
    pub fn q(&self) -> usize {
        7
    }
    /// Start of the velocity.
    pub fn v(&self) -> usize {
        7 + self.nq
    }
    /// Start of the muscle air masses.
    pub fn muscles(&self) -> usize {
        7 + self.nq + self.nv
    }
    /// Index of the tank air mass.
    pub fn tank(&self) -> usize {
        self.muscles() + self.na
    }
    /// Index of the vented air mass.
    pub fn vented(&self) -> usize {
        self.tank() + 1
    }
    /// Total length.
    pub fn len(&self) -> usize {
        self.vented() + 1
    }
    /// Always false (a state has at least the root pose).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Write `config` (root pose and joints) into the state vector.
    pub fn set_configuration(&self, y: &mut [f64], config: &Configuration) {
        y[0..3].copy_from_slice(config.base.trans.as_slice());
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(config.base.rot));
        y[3] = q.w;
        y[4] = q.i;
        y[5] = q.j;
        y[6] = q.k;
        y[self.q()..self.q() + self.nq].copy_from_slice(&config.q);
    }

    /// Read the configuration out of the state vector (normalising the quaternion).
    pub fn configuration(&self, y: &[f64], out: &mut Configuration) {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(y[3], y[4], y[5], y[6]));
        out.base = Pose::new(*q.to_rotation_matrix().matrix(), Vector3::new(y[0], y[1], y[2]));
        out.q.copy_from_slice(&y[self.q()..self.q() + self.nq]);
    }

    /// Renormalise the orientation quaternion after a step.
    pub fn normalize(&self, y: &mut [f64]) {
        let n = (y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]).sqrt();
        if n > 0.0 {
            for x in &mut y[3..7] {
                *x /= n;
            }
        }
    }
}
