//! Fixed-base chains against closed-form mechanics: single and double pendulum.

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use pamkit::multibody::*;
use pamkit::spatial::{Pose, SpatialInertia};

const G: f64 = STANDARD_GRAVITY;

/// Uniform rod of mass m and length l hanging along −z from its frame origin.
fn rod(name: &str, m: f64, l: f64) -> Link {
    let jt = m * l * l / 12.0;
    Link {
        name: name.into(),
        inertia: SpatialInertia::new(
            m,
            Vector3::new(0.0, 0.0, -l / 2.0),
            Matrix3::from_diagonal(&Vector3::new(jt, jt, 1e-6 * jt)),
        ),
    }
}

fn revolute_y(name: &str, home: Pose) -> Joint {
    Joint {
        name: name.into(),
        kind: JointKind::Revolute,
        axis: Vector3::y(),
        origin: Vector3::zeros(),
        home,
        limits: None,
    }
}

/// Two rods in series, pinned to the world at the origin, swinging in the x–z plane.
fn double_pendulum(m1: f64, l1: f64, m2: f64, l2: f64) -> Model {
    let specs = vec![
        LinkSpec {
            link: rod("upper", m1, l1),
            parent: None,
            joint: revolute_y("shoulder", Pose::identity()),
        },
        LinkSpec {
            link: rod("lower", m2, l2),
            parent: Some("upper".into()),
            joint: revolute_y("elbow", Pose::from_translation(Vector3::new(0.0, 0.0, -l1))),
        },
    ];
    Model::new("double_pendulum", specs, vec![]).unwrap()
}

fn config(q: &[f64]) -> Configuration {
    Configuration {
        base: Pose::identity(),
        q: q.to_vec(),
    }
}

#[test]
fn single_pendulum_matches_closed_form() {
    let (m, l) = (0.7, 0.9);
    let specs = vec![LinkSpec {
        link: rod("rod", m, l),
        parent: None,
        joint: revolute_y("pivot", Pose::identity()),
    }];
    let model = Model::new("pendulum", specs, vec![]).unwrap();
    let mut ws = Workspace::new(&model);
    let i_pivot = m * l * l / 3.0;
    for th in [-2.0, -0.3, 0.0, 0.4, 1.2, 3.0] {
        let qdd = forward_dynamics(&model, &mut ws, &config(&[th]), &[0.8], &[0.0]).unwrap()[0];
        // θ̈ = −m g (l/2) sin θ / I_pivot, independent of θ̇ for one link.
        assert_relative_eq!(qdd, -m * G * (l / 2.0) * th.sin() / i_pivot, epsilon = 1e-12);
    }
}

#[test]
fn double_pendulum_matches_lagrangian() {
    let (m1, l1, m2, l2) = (1.3, 0.8, 0.6, 0.5);
    let model = double_pendulum(m1, l1, m2, l2);
    let mut ws = Workspace::new(&model);
    let (c1, c2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    for &(t1, t2, w1, w2) in &[
        (0.3, -0.7, 1.1, -0.4),
        (2.0, 1.0, -3.0, 2.0),
        (0.0, 0.0, 0.0, 0.0),
        (-1.4, 2.9, 0.5, 5.0),
    ] {
        let q = config(&[t1, t2]);
        let m = mass_matrix(&model, &mut ws, &q).clone();
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * f64::cos(t2));
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * f64::cos(t2));
        let m22 = i2 + m2 * c2 * c2;
        assert_relative_eq!(m[(0, 0)], m11, epsilon = 1e-12);
        assert_relative_eq!(m[(0, 1)], m12, epsilon = 1e-12);
        assert_relative_eq!(m[(1, 0)], m12, epsilon = 1e-12);
        assert_relative_eq!(m[(1, 1)], m22, epsilon = 1e-12);
        let h = bias_forces(&model, &mut ws, &q, &[w1, w2]).clone();
        let s2 = f64::sin(t2);
        let h1 = -m2 * l1 * c2 * s2 * (2.0 * w1 * w2 + w2 * w2)
            + (m1 * c1 + m2 * l1) * G * f64::sin(t1)
            + m2 * c2 * G * f64::sin(t1 + t2);
        let h2 = m2 * l1 * c2 * s2 * w1 * w1 + m2 * c2 * G * f64::sin(t1 + t2);
        assert_relative_eq!(h[0], h1, epsilon = 1e-11);
        assert_relative_eq!(h[1], h2, epsilon = 1e-11);
    }
}

fn energy(model: &Model, ws: &mut Workspace, q: &[f64], v: &[f64]) -> f64 {
    forward_velocity(model, ws, &config(q), v);
    kinetic_energy(model, ws) + potential_energy(model, ws)
}

#[test]
fn double_pendulum_conserves_energy() {
    let model = double_pendulum(1.0, 0.6, 0.8, 0.7);
    let mut ws = Workspace::new(&model);
    let mut x = [1.2, -0.5, 0.0, 2.0];
    let e0 = energy(&model, &mut ws, &x[..2], &x[2..]);
    let f = |ws: &mut Workspace, s: &[f64; 4]| -> [f64; 4] {
        let a = forward_dynamics(&model, ws, &config(&s[..2]), &s[2..], &[0.0, 0.0]).unwrap();
        [s[2], s[3], a[0], a[1]]
    };
    let dt = 1e-3;
    for _ in 0..3000 {
        let k1 = f(&mut ws, &x);
        let k2 = f(&mut ws, &std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
        let k3 = f(&mut ws, &std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
        let k4 = f(&mut ws, &std::array::from_fn(|i| x[i] + dt * k3[i]));
        for i in 0..4 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let e1 = energy(&model, &mut ws, &x[..2], &x[2..]);
    // A chaotic 3 s swing; RK4 at 1 ms keeps energy to ~1e-9 relative.
    assert!((e1 - e0).abs() < 1e-7 * e0.abs().max(1.0), "energy drift {} J", e1 - e0);
    // ...and the motion is non-trivial.
    assert!(x[2].abs() + x[3].abs() > 0.1);
}

#[test]
fn kinetic_energy_is_quadratic_form_of_mass_matrix() {
    let model = double_pendulum(1.0, 0.6, 0.8, 0.7);
    let mut ws = Workspace::new(&model);
    let q = config(&[0.4, 1.7]);
    let v = [0.9, -2.3];
    let m = mass_matrix(&model, &mut ws, &q).clone();
    forward_velocity(&model, &mut ws, &q, &v);
    let vv = nalgebra::DVector::from_column_slice(&v);
    assert_relative_eq!(kinetic_energy(&model, &ws), 0.5 * vv.dot(&(&m * &vv)), epsilon = 1e-12);
}
