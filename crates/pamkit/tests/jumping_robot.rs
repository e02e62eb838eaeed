//! The built-in jumping robot against independent derivations: virtual work for the
//! symmetric crouch collapse, momentum balance for the ground reaction forces,
//! finite differences for the Jacobians, and SDF ≡ URDF.

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector, Vector3};
use pamkit::multibody::*;
use pamkit::robots::jumping::{self, LINK_LENGTH as L};
use pamkit::spatial::{se3_exp, se3_log, so3_log};

const G: f64 = STANDARD_GRAVITY;
const R: f64 = 0.02;
const M_SHANK: f64 = 0.285;
const M_THIGH: f64 = 0.428;
const M_TORSO: f64 = 0.883;

/// Small deterministic generator for test inputs.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn vec(&mut self, n: usize, s: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.uniform(-s, s))
    }
}

fn robot() -> (Model, Workspace) {
    let m = jumping::model().expect("built-in SDF loads");
    let ws = Workspace::new(&m);
    (m, ws)
}

fn q(model: &Model, name: &str) -> usize {
    model.v_of_q(model.q_index[model.joint_index(name).unwrap()].unwrap())
}

fn random_config(model: &Model, rng: &mut Rng) -> Configuration {
    let mut c = model.neutral();
    let xi = rng.vec(6, 1.0);
    c.base = c
        .base
        .compose(&se3_exp(&nalgebra::Vector6::from_column_slice(xi.as_slice())));
    for x in c.q.iter_mut() {
        *x = rng.uniform(-1.5, 1.5);
    }
    c
}

#[test]
fn built_in_model_facts() {
    let (model, mut ws) = robot();
    assert_eq!(model.n_links(), 5);
    assert_eq!(model.nv, 10);
    assert!(model.is_floating());
    assert_relative_eq!(
        model.total_mass(),
        2.0 * M_SHANK + 2.0 * M_THIGH + M_TORSO,
        epsilon = 1e-12
    );
    forward_kinematics(&model, &mut ws, &model.neutral());
    let torso = model.link_index("torso").unwrap();
    assert_relative_eq!(ws.pose[torso].trans, Vector3::new(0.0, 0.0, 2.0 * L), epsilon = 1e-12);
    let anchors = ground_anchors(&model, &mut ws);
    let [r, l] = jumping::feet(&model).unwrap();
    assert_relative_eq!((anchors[l] - anchors[r]).norm(), L, epsilon = 1e-12);
}

#[test]
fn crouch_geometry() {
    let (model, mut ws) = robot();
    for deg in [0.0f64, 30.0, 60.0, 75.0] {
        let th = deg.to_radians();
        let c = jumping::crouch(&model, &mut ws, th).unwrap();
        forward_kinematics(&model, &mut ws, &c);
        let torso = &ws.pose[model.link_index("torso").unwrap()];
        assert_relative_eq!(torso.trans.z, 2.0 * L * th.cos(), epsilon = 1e-12);
        assert_relative_eq!(torso.rot, nalgebra::Matrix3::identity(), epsilon = 1e-12);
        for (side, sign) in [("r", -1.0), ("l", 1.0)] {
            let knee = ws.pose[model.link_index(&format!("shank_{side}")).unwrap()].trans;
            let hip = ws.pose[model.link_index(&format!("thigh_{side}")).unwrap()].trans;
            let foot = {
                let k = &model.contacts[model.contact_index(&format!("foot_{side}")).unwrap()];
                ws.pose[k.link].transform_point(&k.point)
            };
            assert_relative_eq!(foot.z, 0.0, epsilon = 1e-12);
            assert_relative_eq!(hip.x, foot.x, epsilon = 1e-12);
            // Knees point outward: away from the middle by L sin θ.
            assert_relative_eq!(knee.x - foot.x, sign * L * th.sin(), epsilon = 1e-12);
        }
    }
}

/// θ̈ of the symmetric collapse with zero torques, by Lagrange on the 1-DOF
/// mechanism: θ̈ = −V′(θ)/m_eff(θ) at rest (derived by hand, not from the code).
fn collapse_rate(th: f64) -> f64 {
    let j = |m: f64| m * (3.0 * R * R + L * L) / 12.0;
    let (s, c) = th.sin_cos();
    let m_eff = 2.0 * (M_SHANK * L * L / 4.0 + j(M_SHANK) + M_THIGH * L * L / 4.0 * (c * c + 9.0 * s * s) + j(M_THIGH))
        + M_TORSO * 4.0 * L * L * s * s;
    G * L * s * (M_SHANK + 3.0 * M_THIGH + 2.0 * M_TORSO) / m_eff
}

#[test]
fn crouch_collapse_matches_virtual_work() {
    let (model, mut ws) = robot();
    let feet = jumping::feet(&model).unwrap();
    for deg in [15.0f64, 45.0, 60.0, 80.0] {
        let th = deg.to_radians();
        let c = jumping::crouch(&model, &mut ws, th).unwrap();
        let qdd = constrained_forward_dynamics(&model, &mut ws, &c, &[0.0; 10], &[0.0; 10], &feet)
            .unwrap()
            .clone();
        let thdd = collapse_rate(th);
        assert_relative_eq!(qdd[q(&model, "knee_r")], 2.0 * thdd, max_relative = 1e-10);
        assert_relative_eq!(qdd[q(&model, "knee_l")], 2.0 * thdd, max_relative = 1e-10);
        assert_relative_eq!(qdd[q(&model, "hip_r")], -thdd, max_relative = 1e-10);
        assert_relative_eq!(qdd[q(&model, "hip_l")], -thdd, max_relative = 1e-10);
        // Torso: level, no rotation, falls at z̈ = −2L sin θ θ̈ (at rest).
        assert_relative_eq!(qdd[5], -2.0 * L * th.sin() * thdd, max_relative = 1e-10);
        for k in [0, 1, 2, 3, 4] {
            assert!(qdd[k].abs() < 1e-10, "torso acceleration component {k} = {}", qdd[k]);
        }
    }
}

#[test]
fn ground_reaction_balances_momentum() {
    let (model, mut ws) = robot();
    let feet = jumping::feet(&model).unwrap();
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mtot = model.total_mass();
    for _ in 0..20 {
        let c = jumping::crouch(&model, &mut ws, rng.uniform(0.1, 1.2)).unwrap();
        // A velocity the closed chain allows: project a random one onto the null space of J.
        forward_velocity(&model, &mut ws, &c, &[0.0; 10]);
        contact_jacobian(&model, &mut ws, &[0.0; 10], &feet);
        let j = ws.contact_jac.rows(0, ws.contact_rows).into_owned();
        let v0 = rng.vec(10, 1.0);
        let v = &v0 - j.clone().pseudo_inverse(1e-10).unwrap() * (&j * &v0);
        assert!((&j * &v).norm() < 1e-10);
        let mut tau = rng.vec(10, 20.0);
        tau.rows_mut(0, 6).fill(0.0);
        let qdd = constrained_forward_dynamics(&model, &mut ws, &c, v.as_slice(), tau.as_slice(), &feet)
            .unwrap()
            .clone();
        let lam = ws.contact_force.rows(0, ws.contact_rows).into_owned();
        forward_acceleration(&model, &mut ws, &c, v.as_slice(), qdd.as_slice());
        let a_com = com_acceleration(&model, &ws);
        // Newton for the whole robot: Σ ground forces = m (a_com − g).
        let total = Vector3::new(lam[0] + lam[5], lam[1] + lam[6], lam[2] + lam[7]);
        assert_relative_eq!(total, (a_com - model.gravity) * mtot, epsilon = 1e-9);
        // The equations of motion and the contact constraint both hold.
        let m = mass_matrix(&model, &mut ws, &c).clone();
        let h = bias_forces(&model, &mut ws, &c, v.as_slice()).clone();
        forward_velocity(&model, &mut ws, &c, v.as_slice());
        contact_jacobian(&model, &mut ws, v.as_slice(), &feet);
        let j = ws.contact_jac.rows(0, ws.contact_rows).into_owned();
        let b = ws.contact_bias.rows(0, ws.contact_rows).into_owned();
        assert!((&m * &qdd + &h - &tau - j.transpose() * &lam).norm() < 1e-9);
        assert!((&j * &qdd + &b).norm() < 1e-9);
    }
}

#[test]
fn free_fall_accelerates_com_at_g() {
    let (model, mut ws) = robot();
    let mut rng = Rng(42);
    for _ in 0..10 {
        let c = random_config(&model, &mut rng);
        let v = rng.vec(10, 2.0);
        let mut tau = rng.vec(10, 5.0);
        tau.rows_mut(0, 6).fill(0.0);
        let qdd = forward_dynamics(&model, &mut ws, &c, v.as_slice(), tau.as_slice())
            .unwrap()
            .clone();
        forward_acceleration(&model, &mut ws, &c, v.as_slice(), qdd.as_slice());
        assert_relative_eq!(com_acceleration(&model, &ws), model.gravity, epsilon = 1e-10);
    }
}

#[test]
fn rnea_inverts_forward_dynamics_and_crba_matches_rnea() {
    let (model, mut ws) = robot();
    let mut rng = Rng(7);
    for _ in 0..10 {
        let c = random_config(&model, &mut rng);
        let v = rng.vec(10, 2.0);
        let tau = rng.vec(10, 5.0);
        let qdd = forward_dynamics(&model, &mut ws, &c, v.as_slice(), tau.as_slice())
            .unwrap()
            .clone();
        let back = rnea(&model, &mut ws, &c, v.as_slice(), qdd.as_slice(), None).clone();
        assert_relative_eq!(back, tau, epsilon = 1e-9);
        let m = mass_matrix(&model, &mut ws, &c).clone();
        let h0 = rnea(&model, &mut ws, &c, &[0.0; 10], &[0.0; 10], None).clone();
        for k in 0..10 {
            let mut e = [0.0; 10];
            e[k] = 1.0;
            let col = rnea(&model, &mut ws, &c, &[0.0; 10], &e, None).clone() - &h0;
            assert_relative_eq!(m.column(k).into_owned(), col, epsilon = 1e-10);
        }
        assert!(m.clone().cholesky().is_some(), "M must be positive definite");
        assert_relative_eq!(m.clone(), m.transpose(), epsilon = 1e-14);
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let (model, mut ws) = robot();
    let mut rng = Rng(99);
    let feet = jumping::feet(&model).unwrap();
    let eps = 1e-6;
    for _ in 0..5 {
        let c = random_config(&model, &mut rng);
        let v = rng.vec(10, 1.5);
        forward_velocity(&model, &mut ws, &c, v.as_slice());
        let link = model.link_index("shank_l").unwrap();
        let mut jb = DMatrix::zeros(6, 10);
        body_jacobian(&model, &ws, link, &mut jb);
        assert_relative_eq!(
            jb.clone() * &v,
            DVector::from_column_slice(ws.twist[link].as_slice()),
            epsilon = 1e-12
        );
        contact_jacobian(&model, &mut ws, v.as_slice(), &feet);
        let jc = ws.contact_jac.rows(0, 10).into_owned();
        let bias = ws.contact_bias.rows(0, 10).into_owned();
        let t0 = ws.pose[link];
        let feet_at = |ws: &Workspace| -> Vec<(Vector3<f64>, nalgebra::Matrix3<f64>)> {
            feet.iter()
                .map(|&f| {
                    let k = &model.contacts[f];
                    (ws.pose[k.link].transform_point(&k.point), ws.pose[k.link].rot)
                })
                .collect()
        };
        let (e1, e2) = pin_normals(&Vector3::y());
        for k in 0..10 {
            let mut e = DVector::zeros(10);
            e[k] = 1.0;
            let mut cp = c.clone();
            integrate_configuration(&model, &mut cp, e.as_slice(), eps);
            let mut cm = c.clone();
            integrate_configuration(&model, &mut cm, e.as_slice(), -eps);
            forward_kinematics(&model, &mut ws, &cp);
            let (tp, fp) = (ws.pose[link], feet_at(&ws));
            forward_kinematics(&model, &mut ws, &cm);
            let (tm, fm) = (ws.pose[link], feet_at(&ws));
            let fd = (se3_log(&t0.inverse().compose(&tp)) - se3_log(&t0.inverse().compose(&tm))) / (2.0 * eps);
            assert_relative_eq!(
                jb.column(k).into_owned(),
                DVector::from_column_slice(fd.as_slice()),
                epsilon = 1e-7
            );
            for i in 0..feet.len() {
                // Translation rows: the foot point's velocity; pin rows: the foot link's
                // world angular velocity about the two axes normal to the pin.
                let dp = (fp[i].0 - fm[i].0) / (2.0 * eps);
                let dw = so3_log(&(fp[i].1 * fm[i].1.transpose())) / (2.0 * eps);
                for d in 0..3 {
                    assert_relative_eq!(jc[(5 * i + d, k)], dp[d], epsilon = 1e-7);
                }
                assert_relative_eq!(jc[(5 * i + 3, k)], e1.dot(&dw), epsilon = 1e-7);
                assert_relative_eq!(jc[(5 * i + 4, k)], e2.dot(&dw), epsilon = 1e-7);
            }
        }
        // J̇v by differencing J v along the motion.
        let jv = |ws: &mut Workspace, cc: &Configuration| -> DVector<f64> {
            forward_velocity(&model, ws, cc, v.as_slice());
            contact_jacobian(&model, ws, v.as_slice(), &feet);
            ws.contact_jac.rows(0, 10).into_owned() * &v
        };
        let mut cp = c.clone();
        integrate_configuration(&model, &mut cp, v.as_slice(), eps);
        let mut cm = c.clone();
        integrate_configuration(&model, &mut cm, v.as_slice(), -eps);
        let fd = (jv(&mut ws, &cp) - jv(&mut ws, &cm)) / (2.0 * eps);
        assert_relative_eq!(bias, fd, epsilon = 1e-6);
    }
}

#[test]
fn squeeze_torques_cause_no_motion() {
    // With both feet pinned the chain has 3 DOF and 4 actuators: knee:hip = 1:2 on
    // both legs only squeezes the ground (virtual work 2·(2·1 − 2) = 0 for the collapse).
    let (mut model, mut ws) = robot();
    model.gravity = Vector3::zeros();
    let feet = jumping::feet(&model).unwrap();
    let c = jumping::crouch(&model, &mut ws, 0.7).unwrap();
    let mut tau = [0.0; 10];
    tau[q(&model, "knee_r")] = 1.0;
    tau[q(&model, "hip_r")] = 2.0;
    tau[q(&model, "knee_l")] = 1.0;
    tau[q(&model, "hip_l")] = 2.0;
    let qdd = constrained_forward_dynamics(&model, &mut ws, &c, &[0.0; 10], &tau, &feet)
        .unwrap()
        .clone();
    assert!(qdd.norm() < 1e-10, "q̈ = {qdd}");
    assert!(ws.contact_force[0].abs() > 1.0, "the squeeze must push on the ground");
    assert_relative_eq!(ws.contact_force[0], -ws.contact_force[5], epsilon = 1e-10);
}

#[test]
fn static_holding_torques_match_virtual_work() {
    let (model, mut ws) = robot();
    let feet = jumping::feet(&model).unwrap();
    for deg in [20.0f64, 60.0] {
        let th = deg.to_radians();
        let c = jumping::crouch(&model, &mut ws, th).unwrap();
        let sol = contact_inverse_dynamics(&model, &mut ws, &c, &[0.0; 10], &[0.0; 4], &feet).unwrap();
        // Virtual work on the symmetric collapse: 2(2τ_k − τ_h) = V′(θ); minimum norm
        // along the squeeze direction (1, 2) gives τ = (2, −1)·V′/10.
        let dv = -G * L * th.sin() * (M_SHANK + 3.0 * M_THIGH + 2.0 * M_TORSO);
        let names = model.q_names();
        for (k, name) in names.iter().enumerate() {
            let expect = if name.starts_with("knee") {
                2.0 * dv / 10.0
            } else {
                -dv / 10.0
            };
            assert_relative_eq!(sol.joint_torque[k], expect, max_relative = 1e-8);
        }
        // Round trip: those torques hold the crouch still, each foot carrying half the weight.
        let mut tau = vec![0.0; 10];
        for k in 0..4 {
            tau[model.v_of_q(k)] = sol.joint_torque[k];
        }
        let qdd = constrained_forward_dynamics(&model, &mut ws, &c, &[0.0; 10], &tau, &feet)
            .unwrap()
            .clone();
        assert!(qdd.norm() < 1e-9, "q̈ = {qdd}");
        assert_relative_eq!(ws.contact_force[2], model.total_mass() * G / 2.0, max_relative = 1e-10);
        assert_relative_eq!(ws.contact_force[7], model.total_mass() * G / 2.0, max_relative = 1e-10);
    }
}

#[test]
fn inverse_dynamics_rejects_impossible_accelerations() {
    let (model, mut ws) = robot();
    let feet = jumping::feet(&model).unwrap();
    let c = jumping::crouch(&model, &mut ws, 0.5).unwrap();
    // Bending only the right knee cannot keep both feet pinned with a level... any torso.
    let err = contact_inverse_dynamics(&model, &mut ws, &c, &[0.0; 10], &[5.0, 0.0, 0.0, 0.0], &feet);
    assert!(matches!(err, Err(InverseDynamicsError::Infeasible { .. })), "{err:?}");
}

#[test]
fn sdf_and_urdf_give_identical_dynamics() {
    let sdf = jumping::model().unwrap();
    let urdf = jumping::model_from_urdf().unwrap();
    let mut ws_s = Workspace::new(&sdf);
    let mut ws_u = Workspace::new(&urdf);
    let feet = jumping::feet(&sdf).unwrap();
    let mut rng = Rng(2024);
    for _ in 0..10 {
        let c = random_config(&sdf, &mut rng);
        let v = rng.vec(10, 2.0);
        let tau = rng.vec(10, 5.0);
        let ms = mass_matrix(&sdf, &mut ws_s, &c).clone();
        let mu = mass_matrix(&urdf, &mut ws_u, &c).clone();
        assert_relative_eq!(ms, mu, epsilon = 1e-12);
        let a = constrained_forward_dynamics(&sdf, &mut ws_s, &c, v.as_slice(), tau.as_slice(), &feet)
            .unwrap()
            .clone();
        let b = constrained_forward_dynamics(&urdf, &mut ws_u, &c, v.as_slice(), tau.as_slice(), &feet)
            .unwrap()
            .clone();
        assert_relative_eq!(a, b, epsilon = 1e-9);
    }
}

#[test]
fn plastic_impact_stops_the_feet_and_never_adds_energy() {
    let (model, mut ws) = robot();
    let feet = jumping::feet(&model).unwrap();
    let mut rng = Rng(77);
    for _ in 0..10 {
        let c = jumping::crouch(&model, &mut ws, rng.uniform(0.2, 1.0)).unwrap();
        let v0 = rng.vec(10, 2.0);
        let mut v = v0.clone();
        forward_velocity(&model, &mut ws, &c, v0.as_slice());
        let ke0 = kinetic_energy(&model, &ws);
        plastic_impact(&model, &mut ws, &c, v.as_mut_slice(), &feet).unwrap();
        forward_velocity(&model, &mut ws, &c, v.as_slice());
        let ke1 = kinetic_energy(&model, &ws);
        contact_jacobian(&model, &mut ws, v.as_slice(), &feet);
        let j = ws.contact_jac.rows(0, ws.contact_rows).into_owned();
        assert!((&j * &v).norm() < 1e-10, "feet must be at rest after impact");
        assert!(ke1 <= ke0 + 1e-12);
        // Momentum balance: the change of total momentum equals the ground impulse.
        let mtot = model.total_mass();
        forward_velocity(&model, &mut ws, &c, v0.as_slice());
        let p0 = com_velocity(&model, &ws) * mtot;
        forward_velocity(&model, &mut ws, &c, v.as_slice());
        let p1 = com_velocity(&model, &ws) * mtot;
        // Recompute the impulse from a fresh call (plastic_impact leaves it in contact_force).
        let mut v2 = v0.clone();
        plastic_impact(&model, &mut ws, &c, v2.as_mut_slice(), &feet).unwrap();
        let imp = Vector3::new(
            ws.contact_force[0] + ws.contact_force[5],
            ws.contact_force[1] + ws.contact_force[6],
            ws.contact_force[2] + ws.contact_force[7],
        );
        assert_relative_eq!(p1 - p0, imp, epsilon = 1e-9);
    }
}
