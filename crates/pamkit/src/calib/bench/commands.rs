//! The thesis' open-loop pressure commands (§3.2.1): for a target pose, each muscle's
//! pressure is the one that gives the 7.5-N pre-tension at its target contraction, computed
//! from the nominal muscle model, not each muscle's truth.

use super::muscle::BenchMuscle;
use crate::calib::arm::Arm2Dof;

/// Thesis §3.2.1: pressure setpoints (Pa gauge) [m1, m2, m3, m4] for target joint angles
/// `q` (rad): the nominal model's pressure for `arm.pretension` at each target contraction.
pub fn pressures_for_pose(arm: &Arm2Dof, q: [f64; 2]) -> [f64; 4] {
    let nominal = BenchMuscle::nominal();
    let mut p = [0.0; 4];
    for joint in 0..2 {
        let r = arm.pulley_radius[joint];
        let d = r * (q[joint] - arm.nominal_angles[joint]);
        let c = [arm.nominal_contraction + d, arm.nominal_contraction - d];
        for side in 0..2 {
            p[2 * joint + side] = nominal.pressure_for_tension(arm.pretension, c[side]);
        }
    }
    p
}

/// Thesis §3.2.1: pressure setpoints (Pa gauge) for a target end-effector point `x` (m), on
/// the thesis' elbow branch (q2 > 0); `None` when the point is out of reach.
pub fn pressures_for_point(arm: &Arm2Dof, x: [f64; 2]) -> Option<[f64; 4]> {
    arm.inverse_kinematics(x, false)
        .ok()
        .map(|q| pressures_for_pose(arm, q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_give_the_pretension_on_the_nominal_model() {
        let arm = Arm2Dof::thesis();
        let nominal = BenchMuscle::nominal();
        let q = [arm.nominal_angles[0] + 0.3, arm.nominal_angles[1] - 0.5];
        let p = pressures_for_pose(&arm, q);
        for joint in 0..2 {
            let c = arm.muscle_contractions(joint, q[joint]).unwrap();
            for side in 0..2 {
                let f = nominal.force(p[2 * joint + side], c[side]);
                assert!((f - 7.5).abs() < 1e-6, "muscle {} pulls {f} N", 2 * joint + side + 1);
            }
        }
        // The more contracted (left, for q above nominal) muscle needs the higher pressure.
        assert!(p[0] > p[1] && p[3] > p[2]);
        let nominal_p = pressures_for_pose(&arm, arm.nominal_angles);
        assert!(nominal_p.iter().all(|&x| (x - nominal_p[0]).abs() < 1e-6));
        assert!(pressures_for_point(&arm, [2.0, 0.0]).is_none());
    }
}
