//! The rigid sub-graph against pamkit's simulator: on states from its kinematics and
//! dynamics every residual vanishes, and every factor's Jacobian matches finite differences.

use super::*;
use crate::multibody::{
    Configuration, Model, Workspace, constrained_forward_dynamics, contact_jacobian, forward_dynamics, forward_velocity,
};
use crate::plan::graph::{CONSTRAINT_SIGMA, Graph, Linearize, Noise, Values, assert_jacobians_match_fd};
use crate::robots::jumping;
use crate::spatial::{Pose, so3_exp};
use nalgebra::{DMatrix, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random crouch-like configuration: joint angles and base pitch perturbed, base moved.
fn random_config(model: &Model, ws: &mut Workspace, rng: &mut ChaCha8Rng) -> Configuration {
    let mut config = jumping::crouch(model, ws, rng.random_range(0.2..0.9)).unwrap();
    for q in config.q.iter_mut() {
        *q += rng.random_range(-0.4..0.4);
    }
    let pitch = so3_exp(&(Vector3::y() * rng.random_range(-0.3..0.3)));
    config.base = Pose::new(
        pitch * config.base.rot,
        config.base.trans + Vector3::new(rng.random_range(-0.2..0.2), 0.0, rng.random_range(-0.1..0.3)),
    );
    config
}

/// A random velocity that keeps the `pinned` contacts still (null space of their Jacobian).
fn random_velocity(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    pinned: &[usize],
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let nv = model.nv;
    let raw: Vec<f64> = (0..nv).map(|_| rng.random_range(-1.5..1.5)).collect();
    if pinned.is_empty() {
        return raw;
    }
    let zero = vec![0.0; nv];
    forward_velocity(model, ws, config, &zero);
    contact_jacobian(model, ws, &zero, pinned);
    let j: DMatrix<f64> = ws.contact_jac.rows(0, ws.contact_rows).into_owned();
    let eig = (j.transpose() * &j).symmetric_eigen();
    let tol = 1e-9 * eig.eigenvalues.amax();
    let mut v = nalgebra::DVector::zeros(nv);
    for (k, &lam) in eig.eigenvalues.iter().enumerate() {
        if lam < tol {
            v += eig.eigenvectors.column(k) * raw[k];
        }
    }
    assert!((&j * &v).amax() < 1e-10);
    v.as_slice().to_vec()
}

/// Simulate one random state with `pinned` contacts held; returns the filled knot and τ applied.
fn simulate(model: &Model, pinned: &[usize], seed: u64) -> (KnotState, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ws = Workspace::new(model);
    let config = random_config(model, &mut ws, &mut rng);
    let v = random_velocity(model, &mut ws, &config, pinned, &mut rng);
    let mut tau = vec![0.0; model.nv];
    for t in tau.iter_mut().skip(6) {
        *t = rng.random_range(-80.0..80.0);
    }
    let a = if pinned.is_empty() {
        forward_dynamics(model, &mut ws, &config, &v, &tau)
            .unwrap()
            .as_slice()
            .to_vec()
    } else {
        constrained_forward_dynamics(model, &mut ws, &config, &v, &tau, pinned)
            .unwrap()
            .as_slice()
            .to_vec()
    };
    let lambda = ws.contact_force.as_slice()[..model.contact_rows(pinned)].to_vec();
    let state = fill_knot(model, &mut ws, &config, &v, &a, pinned, &lambda).unwrap();
    (state, tau)
}

/// The knot's graph with `pinned` contacts held and the others aerial.
fn knot_graph(model: &Model, state: &KnotState, pinned: &[usize]) -> (Graph, Values, KnotKeys) {
    let mut values = Values::new();
    let keys = KnotKeys::insert(model, state, &mut values).unwrap();
    let modes: Vec<ContactMode> = (0..model.contacts.len())
        .map(|c| {
            if pinned.contains(&c) {
                ContactMode::Pinned(PinnedFoot::at(model, c, state).unwrap())
            } else {
                ContactMode::Aerial
            }
        })
        .collect();
    let mut graph = Graph::new();
    let n = add_knot_factors(&mut graph, model, &keys, &modes, CONSTRAINT_SIGMA).unwrap();
    assert_eq!(n, graph.len());
    (graph, values, keys)
}

/// Largest |r| over the graph, with the kind of the worst factor.
fn worst_residual(graph: &Graph, values: &Values) -> (f64, &'static str) {
    let mut worst = (0.0, "");
    for f in graph.factors() {
        let mut r = vec![0.0; f.residual_dim()];
        f.evaluate(values, &mut r).unwrap();
        let m = r.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if m > worst.0 || m.is_nan() {
            worst = (m, f.kind());
        }
    }
    worst
}

fn check_consistency(pinned: &[usize], seeds: std::ops::Range<u64>) -> f64 {
    let model = jumping::model().unwrap();
    let mut overall = 0.0f64;
    for seed in seeds {
        let (state, tau) = simulate(&model, pinned, seed);
        let (graph, values, _) = knot_graph(&model, &state, pinned);
        let (worst, kind) = worst_residual(&graph, &values);
        assert!(
            worst < 1e-9,
            "seed {seed}, pinned {pinned:?}: `{kind}` residual {worst:e}"
        );
        // The torques RNEA recovers are the ones the simulator applied, and the floating root
        // is balanced with no wrench through its (virtual) joint.
        for (i, j) in model.joints.iter().enumerate() {
            if let Some(k) = model.q_index[i] {
                assert!((state.tau[k] - tau[model.v_index[i]]).abs() < 1e-9, "{}", j.name);
            }
        }
        assert!(state.wrench[0].amax() < 1e-9, "root wrench {}", state.wrench[0]);
        overall = overall.max(worst);
    }
    overall
}

#[test]
fn residuals_vanish_with_both_feet_pinned() {
    let model = jumping::model().unwrap();
    let feet = jumping::feet(&model).unwrap();
    let worst = check_consistency(&feet, 0..8);
    eprintln!("double support: worst residual {worst:e}");
}

#[test]
fn residuals_vanish_in_flight() {
    let worst = check_consistency(&[], 10..18);
    eprintln!("flight: worst residual {worst:e}");
}

#[test]
fn residuals_vanish_in_single_support() {
    let model = jumping::model().unwrap();
    let [r, l] = jumping::feet(&model).unwrap();
    let worst = check_consistency(&[r], 20..26).max(check_consistency(&[l], 30..36));
    eprintln!("single support: worst residual {worst:e}");
}

#[test]
fn perturbed_states_are_seen() {
    // The residuals are not trivially zero: perturbing a joint rate, a contact force or a
    // torque shows up in the factors that involve it.
    let model = jumping::model().unwrap();
    let feet = jumping::feet(&model).unwrap();
    let (state, _) = simulate(&model, &feet, 3);
    for perturb in 0..3 {
        let mut s = state.clone();
        match perturb {
            0 => s.qd[1] += 1e-3,
            1 => s.contact_wrench[feet[0]][5] += 1e-3,
            _ => s.tau[2] += 1e-3,
        }
        let (graph, mut values, keys) = knot_graph(&model, &state, &feet);
        keys.assign(&model, &s, &mut values).unwrap();
        let (worst, _) = worst_residual(&graph, &values);
        assert!(worst > 1e-4, "perturbation {perturb} unseen: {worst:e}");
    }
}

#[test]
fn every_knot_factor_matches_finite_differences() {
    let model = jumping::model().unwrap();
    let feet = jumping::feet(&model).unwrap();
    for (pinned, seed) in [(&feet[..], 40), (&feet[..1], 41), (&[][..], 42)] {
        let (mut state, _) = simulate(&model, pinned, seed);
        // Away from the consistent state too, so that no residual sits at a special point.
        for w in state.contact_wrench.iter_mut().chain(state.wrench.iter_mut()) {
            w[1] += 3.0;
            w[4] -= 2.0;
        }
        for x in state.qd.iter_mut() {
            *x += 0.3;
        }
        let (graph, values, keys) = knot_graph(&model, &state, pinned);
        for f in graph.factors() {
            assert_jacobians_match_fd(f.as_ref(), &values, 1e-6);
        }
        // The guards, on the first foot.
        let c = feet[0];
        let link = model.contacts[c].link;
        let lift = LiftoffGuard::new(keys.pose[link], keys.contact_wrench[c], Noise::unit(1)).unwrap();
        assert_jacobians_match_fd(&lift, &values, 1e-6);
        let touch = TouchdownGuard::new(&model, c, keys.pose[link], 0.0, Noise::unit(1)).unwrap();
        assert_jacobians_match_fd(&touch, &values, 1e-6);
    }
}

#[test]
fn guards_measure_normal_force_and_foot_height() {
    let model = jumping::model().unwrap();
    let feet = jumping::feet(&model).unwrap();
    let mut ws = Workspace::new(&model);
    let config = jumping::crouch(&model, &mut ws, 0.6).unwrap();
    let v = vec![0.0; model.nv];
    let tau = vec![0.0; model.nv];
    let a = constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet)
        .unwrap()
        .as_slice()
        .to_vec();
    let lambda = ws.contact_force.as_slice()[..10].to_vec();
    let state = fill_knot(&model, &mut ws, &config, &v, &a, &feet, &lambda).unwrap();
    let mut values = Values::new();
    let keys = KnotKeys::insert(&model, &state, &mut values).unwrap();
    let mut weight = 0.0;
    for (i, &c) in feet.iter().enumerate() {
        let link = model.contacts[c].link;
        let lift = LiftoffGuard::new(keys.pose[link], keys.contact_wrench[c], Noise::unit(1)).unwrap();
        let mut r = [0.0];
        lift.evaluate(&values, &mut r).unwrap();
        assert!(
            (r[0] - lambda[5 * i + 2]).abs() < 1e-9,
            "{} vs {}",
            r[0],
            lambda[5 * i + 2]
        );
        weight += r[0];
        let touch = TouchdownGuard::new(&model, c, keys.pose[link], 0.0, Noise::unit(1)).unwrap();
        touch.evaluate(&values, &mut r).unwrap();
        assert!(r[0].abs() < 1e-12, "crouched foot height {}", r[0]);
        let raised = TouchdownGuard::new(&model, c, keys.pose[link], -0.1, Noise::unit(1)).unwrap();
        raised.evaluate(&values, &mut r).unwrap();
        assert!((r[0] - 0.1).abs() < 1e-12);
    }
    // Unpowered, the robot sags: the feet carry less than its weight, but push up.
    let mg = model.total_mass() * 9.81;
    assert!(weight > 0.0 && weight < mg, "{weight} vs {mg}");
}

#[test]
fn bad_inputs_give_typed_errors() {
    let model = jumping::model().unwrap();
    let (state, _) = simulate(&model, &[], 50);
    let mut values = Values::new();
    let keys = KnotKeys::insert(&model, &state, &mut values).unwrap();
    let n = |d| Noise::unit(d);
    assert!(matches!(
        JointPose::for_knot(&model, 7, &keys, n(6)),
        Err(RigidError::JointOutOfRange { index: 7, len: 5 })
    ));
    assert!(matches!(
        JointTwist::for_knot(&model, 0, &keys, n(6)),
        Err(RigidError::UnsupportedJoint { .. })
    ));
    assert!(matches!(
        JointAcceleration::for_knot(&model, 1, &keys, n(5)),
        Err(RigidError::Graph(_))
    ));
    assert!(matches!(
        LinkWrench::for_knot(&model, 9, &keys, n(6)),
        Err(RigidError::LinkOutOfRange { index: 9, .. })
    ));
    assert!(matches!(
        PinnedFoot::at(&model, 4, &state),
        Err(RigidError::ContactOutOfRange { index: 4, len: 2 })
    ));
    let mut short = keys.clone();
    short.tau.pop();
    assert!(matches!(
        JointTorque::for_knot(&model, 4, &short, n(1)),
        Err(RigidError::MissingKey { .. })
    ));
    let mut ws = Workspace::new(&model);
    let config = model.neutral();
    let v = vec![0.0; model.nv];
    assert!(matches!(
        fill_knot(&model, &mut ws, &config, &v[1..], &v, &[], &[]),
        Err(RigidError::Dimension { .. })
    ));
    assert!(matches!(
        fill_knot(&model, &mut ws, &config, &v, &v, &[0], &[0.0; 3]),
        Err(RigidError::Dimension { expected: 5, .. })
    ));
    assert!(matches!(
        fill_knot(&model, &mut ws, &config, &v, &v, &[0, 0], &[0.0; 10]),
        Err(RigidError::DuplicateContact(0))
    ));
    assert!(matches!(
        fill_knot(&model, &mut ws, &config, &v, &v, &[3], &[0.0; 10]),
        Err(RigidError::ContactOutOfRange { index: 3, .. })
    ));
    let mut nan = v.clone();
    nan[2] = f64::NAN;
    assert!(matches!(
        fill_knot(&model, &mut ws, &config, &nan, &v, &[], &[]),
        Err(RigidError::NotFinite(_))
    ));
    let mut graph = Graph::new();
    assert!(matches!(
        add_knot_factors(&mut graph, &model, &keys, &[ContactMode::Aerial], 1e-6),
        Err(RigidError::Dimension { .. })
    ));
    assert!(add_knot_factors(&mut graph, &model, &keys, &[ContactMode::Aerial; 2], -1.0).is_err());

    // θ keys must be given exactly for joints that have a θ; fixed joints have no torque.
    let arm = arm_model(true);
    let fixed = JointModel::from_model(&arm, 0).unwrap();
    let (p, th) = (keys.pose[0], keys.q[0]);
    assert!(matches!(
        JointPose::new(fixed.clone(), None, p, Some(th), n(6)),
        Err(RigidError::Graph(_))
    ));
    assert!(JointPose::new(fixed, None, p, None, n(6)).is_ok());
    let revolute = JointModel::from_model(&model, 1).unwrap();
    assert!(matches!(
        JointTwist::new(revolute, None, keys.twist[1], None, n(6)),
        Err(RigidError::Graph(_))
    ));
    let (arm_state, _) = {
        let mut ws = Workspace::new(&arm);
        let c = arm.neutral();
        let z = vec![0.0; arm.nv];
        (fill_knot(&arm, &mut ws, &c, &z, &z, &[], &[]).unwrap(), ())
    };
    let mut arm_values = Values::new();
    let arm_keys = KnotKeys::insert(&arm, &arm_state, &mut arm_values).unwrap();
    assert!(matches!(
        JointTorque::for_knot(&arm, 3, &arm_keys, n(1)),
        Err(RigidError::UnsupportedJoint { .. })
    ));
}

/// A fixed-base 3-D tree the jumping robot does not exercise: a revolute (or fixed) root joint
/// to the world (no parent variables), a prismatic joint, a link with two children, one through
/// a fixed joint, skewed axes with off-origin pivots, and a point contact at the tip.
fn arm_model(fixed_root: bool) -> Model {
    use crate::multibody::{ContactKind, ContactSpec, Joint, JointKind, Link, LinkSpec};
    use crate::spatial::SpatialInertia;
    let link = |name: &str, m: f64, com: Vector3<f64>| Link {
        name: name.into(),
        inertia: SpatialInertia::new(
            m,
            com,
            nalgebra::Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, 0.002, 0.0, 0.002, 0.025),
        ),
    };
    let joint = |name: &str, kind, axis: Vector3<f64>, origin, home| Joint {
        name: name.into(),
        kind,
        axis: axis.normalize(),
        origin,
        home,
        limits: None,
    };
    let specs = vec![
        LinkSpec {
            link: link("base", 1.2, Vector3::new(0.1, 0.0, 0.2)),
            parent: None,
            joint: joint(
                "j0",
                if fixed_root {
                    JointKind::Fixed
                } else {
                    JointKind::Revolute
                },
                Vector3::new(0.1, 0.2, 1.0),
                Vector3::new(0.05, -0.02, 0.0),
                Pose::from_xyz_rpy(Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.1, 0.0, 0.0)),
            ),
        },
        LinkSpec {
            link: link("slider", 0.8, Vector3::new(0.0, 0.05, 0.1)),
            parent: Some("base".into()),
            joint: joint(
                "j1",
                JointKind::Prismatic,
                Vector3::new(1.0, 0.3, -0.2),
                Vector3::zeros(),
                Pose::from_xyz_rpy(Vector3::new(0.2, 0.0, 0.4), Vector3::new(0.0, 0.3, -0.2)),
            ),
        },
        LinkSpec {
            link: link("tip", 0.5, Vector3::new(0.0, 0.0, -0.15)),
            parent: Some("slider".into()),
            joint: joint(
                "j2",
                JointKind::Revolute,
                Vector3::new(0.0, 1.0, 0.2),
                Vector3::new(0.0, 0.03, 0.1),
                Pose::from_xyz_rpy(Vector3::new(0.0, 0.1, 0.3), Vector3::new(0.2, 0.0, 0.5)),
            ),
        },
        LinkSpec {
            link: link("tool", 0.3, Vector3::new(0.05, 0.0, 0.0)),
            parent: Some("slider".into()),
            joint: joint(
                "j3",
                JointKind::Fixed,
                Vector3::x(),
                Vector3::zeros(),
                Pose::from_xyz_rpy(Vector3::new(0.1, -0.1, 0.05), Vector3::new(0.0, 0.4, 0.1)),
            ),
        },
    ];
    let contacts = vec![ContactSpec {
        name: "tip_point".into(),
        link: "tip".into(),
        point: Vector3::new(0.02, 0.0, -0.3),
        kind: ContactKind::Point,
    }];
    Model::new("arm", specs, contacts).unwrap()
}

#[test]
fn fixed_base_tree_with_prismatic_fixed_joints_and_point_contact_is_consistent() {
    for (seed, active, fixed_root) in [
        (60u64, vec![], false),
        (61, vec![0], false),
        (62, vec![], true),
        (63, vec![0], true),
    ] {
        let model = arm_model(fixed_root);
        assert!(!model.is_floating() && model.children[1].len() == 2);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut ws = Workspace::new(&model);
        let mut config = model.neutral();
        for q in config.q.iter_mut() {
            *q = rng.random_range(-1.0..1.0);
        }
        let v = random_velocity(&model, &mut ws, &config, &active, &mut rng);
        let tau: Vec<f64> = (0..model.nv).map(|_| rng.random_range(-5.0..5.0)).collect();
        let a = constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &active)
            .unwrap()
            .as_slice()
            .to_vec();
        let lambda = ws.contact_force.as_slice()[..model.contact_rows(&active)].to_vec();
        let state = fill_knot(&model, &mut ws, &config, &v, &a, &active, &lambda).unwrap();
        for (i, j) in model.joints.iter().enumerate() {
            if let Some(k) = model.q_index[i] {
                assert!((state.tau[k] - tau[model.v_index[i]]).abs() < 1e-9, "{}", j.name);
            }
        }
        let (graph, values, keys) = knot_graph(&model, &state, &active);
        // Root joint factors have no parent keys; the root's wrench is a variable here.
        assert!(keys.wrench[0].is_some());
        let (worst, kind) = worst_residual(&graph, &values);
        assert!(worst < 1e-9, "seed {seed}: `{kind}` residual {worst:e}");
        for f in graph.factors() {
            assert_jacobians_match_fd(f.as_ref(), &values, 1e-6);
        }
    }
}

/// One explicit-midpoint step of the free (flight) dynamics with zero torque.
fn midpoint_step(model: &Model, ws: &mut Workspace, config: &mut Configuration, v: &mut [f64], d: f64) {
    use crate::multibody::integrate_configuration;
    let tau = vec![0.0; model.nv];
    let a0 = forward_dynamics(model, ws, config, v, &tau).unwrap().clone();
    let vm: Vec<f64> = v.iter().zip(a0.iter()).map(|(x, y)| x + 0.5 * d * y).collect();
    let mut cm = config.clone();
    integrate_configuration(model, &mut cm, v, 0.5 * d);
    let am = forward_dynamics(model, ws, &cm, &vm, &tau).unwrap().clone();
    integrate_configuration(model, config, &vm, d);
    for (x, y) in v.iter_mut().zip(am.iter()) {
        *x += d * y;
    }
}

#[test]
fn collocation_between_simulated_knots_is_second_order() {
    // A tumbling flight of the jumping robot, integrated finely; knots at t = 0 and t = h.
    let model = jumping::model().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(70);
    let mut ws = Workspace::new(&model);
    let config0 = random_config(&model, &mut ws, &mut rng);
    let v0 = random_velocity(&model, &mut ws, &config0, &[], &mut rng);
    let zero = vec![0.0; model.nv];
    let knot = |ws: &mut Workspace, c: &Configuration, v: &[f64]| {
        let a = forward_dynamics(&model, ws, c, v, &zero).unwrap().as_slice().to_vec();
        fill_knot(&model, ws, c, v, &a, &[], &[]).unwrap()
    };
    let s0 = knot(&mut ws, &config0, &v0);
    let mut prev: Option<f64> = None;
    for h in [0.04, 0.02, 0.01] {
        let (mut c, mut v) = (config0.clone(), v0.clone());
        let m = 4000;
        for _ in 0..m {
            midpoint_step(&model, &mut ws, &mut c, &mut v, h / m as f64);
        }
        let s1 = knot(&mut ws, &c, &v);
        let mut values = Values::new();
        let k0 = KnotKeys::insert(&model, &s0, &mut values).unwrap();
        let k1 = KnotKeys::insert(&model, &s1, &mut values).unwrap();
        // The phase lasts 2h and is split in two steps.
        let dt = values.add_scalar(2.0 * h);
        let mut graph = Graph::new();
        let n = add_knot_collocation(&mut graph, &model, [&k0, &k1], dt, 0.5, 1.0).unwrap();
        assert_eq!(n, 2 * model.nq + 2);
        for f in graph.factors() {
            assert_jacobians_match_fd(f.as_ref(), &values, 1e-6);
        }
        let (worst, kind) = worst_residual(&graph, &values);
        if let Some(p) = prev {
            let ratio = p / worst;
            assert!(
                ratio > 6.0 && ratio < 10.0,
                "h = {h}: `{kind}` {worst:e}, ratio {ratio}"
            );
        }
        prev = Some(worst);
    }
}

#[test]
fn solving_the_knot_graph_reproduces_forward_dynamics() {
    // Fix the state (q, q̇, base pose and twist) and the torques by priors, start every
    // acceleration and wrench at zero and the child poses off: Levenberg–Marquardt on the knot
    // graph must land on pamkit's (constrained) forward dynamics.
    use crate::plan::graph::factors::{PriorPose, PriorScalar, PriorVector};
    use crate::plan::graph::{LmParams, optimize};
    use crate::spatial::se3_exp;
    let model = jumping::model().unwrap();
    let [foot_r, _] = jumping::feet(&model).unwrap();
    for (pinned, seed) in [(vec![], 80u64), (vec![foot_r], 81)] {
        let (state, _) = simulate(&model, &pinned, seed);
        let (mut graph, mut values, keys) = knot_graph(&model, &state, &pinned);
        let c = Noise::constraint;
        for k in 0..model.nq {
            graph.add(PriorScalar::new(keys.q[k], state.q[k], c(1)).unwrap());
            graph.add(PriorScalar::new(keys.qd[k], state.qd[k], c(1)).unwrap());
            graph.add(PriorScalar::new(keys.tau[k], state.tau[k], c(1)).unwrap());
        }
        graph.add(PriorPose::new(keys.pose[0], state.pose[0], c(6)).unwrap());
        let v0: [f64; 6] = std::array::from_fn(|i| state.twist[0][i]);
        graph.add(PriorVector::new(keys.twist[0], v0, c(6)).unwrap());

        let mut init = state.clone();
        let nudge = se3_exp(&nalgebra::Vector6::new(0.02, -0.03, 0.01, 0.01, 0.02, -0.01));
        for i in 0..model.n_links() {
            init.accel[i].fill(0.0);
            init.wrench[i].fill(0.0);
            if i > 0 {
                init.pose[i] = init.pose[i].compose(&nudge);
            }
        }
        init.qdd.fill(0.0);
        for w in init.contact_wrench.iter_mut() {
            w.fill(0.0);
        }
        keys.assign(&model, &init, &mut values).unwrap();
        let report = optimize(&graph, &mut values, LmParams::default()).unwrap();
        assert!(report.converged(), "{report}");
        for k in 0..model.nq {
            let got = values.scalar(keys.qdd[k]).unwrap();
            assert!(
                (got - state.qdd[k]).abs() < 1e-6 * (1.0 + state.qdd[k].abs()),
                "pinned {pinned:?}: q̈[{k}] = {got} vs {}",
                state.qdd[k]
            );
        }
        let acc = values.vector(keys.accel[0]).unwrap();
        for d in 0..6 {
            assert!((acc[d] - state.accel[0][d]).abs() < 1e-6 * (1.0 + state.accel[0][d].abs()));
        }
        let (worst, kind) = worst_residual(&graph, &values);
        assert!(worst < 1e-8, "`{kind}` residual {worst:e} after solving");
    }
}
