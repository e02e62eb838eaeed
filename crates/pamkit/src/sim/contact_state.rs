//! The contact mode of each foot — airborne, stuck or sliding — and the stuck and sliding
//! lists the dynamics take, kept in step with the modes.

use crate::multibody::Slide;
use nalgebra::Vector3;

/// How one contact meets the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FootMode {
    /// Off the ground.
    Airborne,
    /// Pinned where it touched down (or started).
    Stuck,
    /// On the ground, sliding along a unit direction in the ground plane (friction acts along −d).
    Sliding {
        /// Unit slip direction (world, z = 0).
        direction: Vector3<f64>,
    },
}

impl FootMode {
    /// Whether the contact is on the ground (stuck or sliding).
    pub fn on_ground(self) -> bool {
        !matches!(self, FootMode::Airborne)
    }

    /// Lower-case name for reports (`airborne`, `stuck`, `sliding`).
    pub fn name(self) -> &'static str {
        match self {
            FootMode::Airborne => "airborne",
            FootMode::Stuck => "stuck",
            FootMode::Sliding { .. } => "sliding",
        }
    }
}

/// Every contact's mode, with the lists [`crate::model::robot_derivative`] takes. Changing a
/// mode rebuilds the lists in preallocated storage (no allocation after construction).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactModes {
    modes: Vec<FootMode>,
    stuck: Vec<usize>,
    sliding: Vec<Slide>,
    friction: f64,
}

impl ContactModes {
    /// `n` contacts, all airborne; sliding contacts use the Coulomb coefficient `friction`.
    pub fn new(n: usize, friction: f64) -> Self {
        Self {
            modes: vec![FootMode::Airborne; n],
            stuck: Vec::with_capacity(n),
            sliding: Vec::with_capacity(n),
            friction,
        }
    }

    /// Reset every contact: those in the bit mask `stuck` stuck, the others airborne.
    pub fn reset(&mut self, stuck: u32, friction: f64) {
        self.friction = friction;
        for (c, m) in self.modes.iter_mut().enumerate() {
            *m = if stuck & (1 << c) != 0 {
                FootMode::Stuck
            } else {
                FootMode::Airborne
            };
        }
        self.rebuild();
    }

    /// Set contact `c`'s mode.
    pub fn set(&mut self, c: usize, mode: FootMode) {
        self.modes[c] = mode;
        self.rebuild();
    }

    /// Contact `c`'s mode.
    pub fn mode(&self, c: usize) -> FootMode {
        self.modes[c]
    }

    /// Every contact's mode, in model order.
    pub fn modes(&self) -> &[FootMode] {
        &self.modes
    }

    /// Stuck contacts, in model order.
    pub fn stuck(&self) -> &[usize] {
        &self.stuck
    }

    /// Sliding contacts, in model order.
    pub fn sliding(&self) -> &[Slide] {
        &self.sliding
    }

    /// Whether contact `c` is on the ground.
    pub fn on_ground(&self, c: usize) -> bool {
        self.modes[c].on_ground()
    }

    /// Whether no contact is on the ground.
    pub fn in_flight(&self) -> bool {
        self.modes.iter().all(|m| !m.on_ground())
    }

    /// Bit mask of the contacts on the ground.
    pub fn ground_mask(&self) -> u32 {
        mask_of(&self.modes)
    }

    fn rebuild(&mut self) {
        self.stuck.clear();
        self.sliding.clear();
        for (c, m) in self.modes.iter().enumerate() {
            match *m {
                FootMode::Stuck => self.stuck.push(c),
                FootMode::Sliding { direction } => self.sliding.push(Slide {
                    contact: c,
                    direction,
                    friction: self.friction,
                }),
                FootMode::Airborne => {}
            }
        }
    }
}

/// Bit mask (bit c for contact c) of the contacts on the ground in `modes`.
pub fn mask_of(modes: &[FootMode]) -> u32 {
    modes
        .iter()
        .enumerate()
        .filter(|(_, m)| m.on_ground())
        .fold(0, |acc, (c, _)| acc | (1 << c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_follow_the_modes() {
        let mut m = ContactModes::new(3, 0.5);
        m.reset(0b101, 0.5);
        assert_eq!(m.stuck(), &[0, 2]);
        assert!(m.sliding().is_empty());
        assert_eq!(m.ground_mask(), 0b101);
        m.set(
            2,
            FootMode::Sliding {
                direction: Vector3::x(),
            },
        );
        assert_eq!(m.stuck(), &[0]);
        assert_eq!(m.sliding().len(), 1);
        assert_eq!(m.sliding()[0].contact, 2);
        assert_eq!(m.sliding()[0].friction, 0.5);
        assert_eq!(m.ground_mask(), 0b101);
        m.set(0, FootMode::Airborne);
        m.set(2, FootMode::Airborne);
        assert!(m.in_flight());
        assert_eq!(m.ground_mask(), 0);
    }
}
