//! The multibody algorithms agree with one another and with finite differences on seeded
//! random trees (floating base, revolute, prismatic and fixed joints, random axes, offsets and
//! inertias): RNEA against the CRBA mass matrix and bias forces, forward dynamics against RNEA,
//! body twists and Jacobians against differentiated poses, and the work–energy balance.

use nalgebra::{DMatrix, Matrix3, Vector3};
use pamkit::multibody::*;
use pamkit::spatial::{Pose, SpatialInertia, Twist, se3_exp, se3_log};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            uniform(rng, -1.0, 1.0),
            uniform(rng, -1.0, 1.0),
            uniform(rng, -1.0, 1.0),
        );
        if v.norm() > 0.2 && v.norm() <= 1.0 {
            return v.normalize();
        }
    }
}

/// A random tree of `n` links on a floating root: each link's parent is any earlier link.
fn random_tree(seed: u64, n: usize) -> Model {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut specs = Vec::with_capacity(n);
    for i in 0..n {
        let m = uniform(&mut rng, 0.2, 2.0);
        // A solid box's inertia, so the principal moments obey the triangle inequality.
        let (a, b, c) = (
            uniform(&mut rng, 0.05, 0.3),
            uniform(&mut rng, 0.05, 0.3),
            uniform(&mut rng, 0.05, 0.3),
        );
        let d = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
        let link = Link {
            name: format!("l{i}"),
            inertia: SpatialInertia::new(
                m,
                Vector3::new(
                    uniform(&mut rng, -0.1, 0.1),
                    uniform(&mut rng, -0.1, 0.1),
                    uniform(&mut rng, -0.2, 0.0),
                ),
                Matrix3::from_diagonal(&d),
            ),
        };
        let kind = if i == 0 {
            JointKind::Floating
        } else {
            match rng.random_range(0..5) {
                0 => JointKind::Prismatic,
                1 => JointKind::Fixed,
                _ => JointKind::Revolute,
            }
        };
        let twist = Twist::new(
            uniform(&mut rng, -1.0, 1.0),
            uniform(&mut rng, -1.0, 1.0),
            uniform(&mut rng, -1.0, 1.0),
            uniform(&mut rng, -0.3, 0.3),
            uniform(&mut rng, -0.3, 0.3),
            uniform(&mut rng, -0.3, 0.3),
        );
        specs.push(LinkSpec {
            link,
            parent: (i > 0).then(|| format!("l{}", rng.random_range(0..i))),
            joint: Joint {
                name: format!("j{i}"),
                kind,
                axis: unit(&mut rng),
                origin: Vector3::zeros(),
                home: if i == 0 { Pose::identity() } else { se3_exp(&twist) },
                limits: None,
            },
        });
    }
    Model::new("random", specs, Vec::new()).expect("a valid random tree")
}

/// A random configuration (root pose and joint positions) and velocity.
fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> (Configuration, Vec<f64>) {
    let mut config = model.neutral();
    let root = Twist::from_fn(|_, _| uniform(rng, -1.0, 1.0));
    config.base = se3_exp(&root);
    for q in &mut config.q {
        *q = uniform(rng, -1.5, 1.5);
    }
    let v: Vec<f64> = (0..model.nv).map(|_| uniform(rng, -1.0, 1.0)).collect();
    (config, v)
}

const SEEDS: [u64; 4] = [1, 2, 3, 4];

#[test]
fn rnea_equals_the_mass_matrix_times_acceleration_plus_bias_forces() {
    for seed in SEEDS {
        let model = random_tree(seed, 7);
        let mut ws = Workspace::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let (config, v) = random_state(&model, &mut rng);
        let a: Vec<f64> = (0..model.nv).map(|_| uniform(&mut rng, -2.0, 2.0)).collect();
        let tau = rnea(&model, &mut ws, &config, &v, &a, None).clone();
        let m = mass_matrix(&model, &mut ws, &config).clone();
        let h = bias_forces(&model, &mut ws, &config, &v).clone();
        assert!(
            (&m - m.transpose()).norm() < 1e-12 * m.norm(),
            "seed {seed}: M not symmetric"
        );
        assert!(m.clone().cholesky().is_some(), "seed {seed}: M not positive definite");
        let predicted = &m * nalgebra::DVector::from_column_slice(&a) + &h;
        let err = (&tau - &predicted).norm();
        assert!(
            err < 1e-10 * (1.0 + tau.norm()),
            "seed {seed}: |RNEA − (M a + h)| = {err}"
        );
    }
}

#[test]
fn forward_dynamics_inverts_rnea() {
    for seed in SEEDS {
        let model = random_tree(seed, 7);
        let mut ws = Workspace::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
        let (config, v) = random_state(&model, &mut rng);
        let tau: Vec<f64> = (0..model.nv).map(|_| uniform(&mut rng, -3.0, 3.0)).collect();
        let qdd = forward_dynamics(&model, &mut ws, &config, &v, &tau).unwrap().clone();
        let back = rnea(&model, &mut ws, &config, &v, qdd.as_slice(), None).clone();
        for k in 0..model.nv {
            assert!(
                (back[k] - tau[k]).abs() < 1e-9,
                "seed {seed}: τ[{k}] {} against {}",
                back[k],
                tau[k]
            );
        }
    }
}

#[test]
fn body_twists_and_jacobians_match_differentiated_poses() {
    let eps = 1e-6;
    for seed in SEEDS {
        let model = random_tree(seed, 7);
        let mut ws = Workspace::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(300 + seed);
        let (config, v) = random_state(&model, &mut rng);
        forward_velocity(&model, &mut ws, &config, &v);
        let (poses, twists) = (ws.pose.clone(), ws.twist.clone());
        // Central difference of each link pose along v: V_b ≈ log(T(−ε)⁻¹ T(+ε)) / 2ε.
        let mut ahead = config.clone();
        integrate_configuration(&model, &mut ahead, &v, eps);
        let mut behind = config.clone();
        integrate_configuration(&model, &mut behind, &v, -eps);
        forward_kinematics(&model, &mut ws, &ahead);
        let plus = ws.pose.clone();
        forward_kinematics(&model, &mut ws, &behind);
        let minus = ws.pose.clone();
        forward_kinematics(&model, &mut ws, &config);
        let mut jac = DMatrix::zeros(6, model.nv);
        let vv = nalgebra::DVector::from_column_slice(&v);
        for i in 0..model.n_links() {
            let fd = se3_log(&(minus[i].inverse() * plus[i])) / (2.0 * eps);
            let err = (fd - twists[i]).norm();
            assert!(
                err < 1e-6 * (1.0 + twists[i].norm()),
                "seed {seed} link {i}: twist off by {err}"
            );
            body_jacobian(&model, &ws, i, &mut jac);
            let jv = &jac * &vv;
            let err = (0..6).map(|r| (jv[r] - twists[i][r]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-10, "seed {seed} link {i}: J_b v off the body twist by {err}");
            assert!((ws.pose[i].trans - poses[i].trans).norm() < 1e-12);
        }
    }
}

#[test]
fn power_of_the_joint_forces_is_the_rate_of_mechanical_energy() {
    // d/dt (T + V) = τ · v for the free tree (gravity is in V, τ excludes it).
    let dt = 1e-6;
    for seed in SEEDS {
        let model = random_tree(seed, 6);
        let mut ws = Workspace::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(400 + seed);
        let (config, v) = random_state(&model, &mut rng);
        let mut tau: Vec<f64> = (0..model.nv).map(|_| uniform(&mut rng, -2.0, 2.0)).collect();
        tau[..6].fill(0.0);
        let qdd = forward_dynamics(&model, &mut ws, &config, &v, &tau).unwrap().clone();
        let energy = |c: &Configuration, vel: &[f64], ws: &mut Workspace| {
            forward_velocity(&model, ws, c, vel);
            kinetic_energy(&model, ws) + potential_energy(&model, ws)
        };
        let step = |s: f64| {
            let vel: Vec<f64> = v.iter().zip(qdd.iter()).map(|(x, a)| x + s * a).collect();
            let mut c = config.clone();
            // Second order in s: q(s) = q ⊕ (v s + ½ a s²) along the same body velocity path.
            let mid: Vec<f64> = v.iter().zip(qdd.iter()).map(|(x, a)| x + 0.5 * s * a).collect();
            integrate_configuration(&model, &mut c, &mid, s);
            (c, vel)
        };
        let (cp, vp) = step(dt);
        let (cm, vm) = step(-dt);
        let rate = (energy(&cp, &vp, &mut ws) - energy(&cm, &vm, &mut ws)) / (2.0 * dt);
        let power: f64 = tau.iter().zip(&v).map(|(t, x)| t * x).sum();
        assert!(
            (rate - power).abs() < 1e-5 * (1.0 + power.abs()),
            "seed {seed}: dE/dt {rate} against τ·v {power}"
        );
    }
}
