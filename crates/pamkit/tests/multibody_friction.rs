//! Coulomb sliding dynamics and frictional impacts of `multibody::friction` on the jumping
//! robot (an integration test: the built-in robot sits above `multibody` in the layers).
use nalgebra::Vector3;
use pamkit::multibody::*;
use pamkit::robots::jumping;

/// The crouched jumping robot moving (joint rates, a root twist keeping the feet on the
/// ground only approximately) under joint torques.
fn scene() -> (Model, Workspace, Configuration, Vec<f64>, Vec<f64>) {
    let model = jumping::model().unwrap();
    let mut ws = Workspace::new(&model);
    let config = jumping::crouch(&model, &mut ws, 0.9).unwrap();
    let mut v = vec![0.0; model.nv];
    v[6..].copy_from_slice(&[-1.5, 0.7, 0.4, -2.0]);
    let feet = jumping::feet(&model).unwrap();
    pamkit::multibody::root_velocity_for_contacts(&model, &mut ws, &config, &mut v, &feet[..1]);
    let tau: Vec<f64> = (0..model.nv)
        .map(|k| if k < 6 { 0.0 } else { 3.0 - k as f64 })
        .collect();
    (model, ws, config, v, tau)
}

fn accelerations(model: &Model, ws: &mut Workspace, config: &Configuration, v: &[f64], qdd: &[f64]) {
    forward_acceleration(model, ws, config, v, qdd);
}

#[test]
fn a_sliding_foot_keeps_its_height_and_feels_coulomb_friction() {
    let (model, mut ws, config, v, tau) = scene();
    let [r, l] = jumping::feet(&model).unwrap();
    for mu in [0.0, 0.4, 1.2] {
        let slide = Slide {
            contact: l,
            direction: Vector3::new(-1.0, 0.0, 0.0),
            friction: mu,
        };
        let qdd = frictional_forward_dynamics(&model, &mut ws, &config, &v, &tau, &[r], &[slide])
            .unwrap()
            .as_slice()
            .to_vec();
        let mut forces = vec![Vector3::zeros(); model.contacts.len()];
        ground_forces(&model, &ws, &[r], &[slide], &mut forces);
        // Coulomb's law at the sliding foot.
        let f = forces[l];
        assert!(
            (f.x - mu * f.z).abs() < 1e-12 * f.z.abs().max(1.0) && f.y.abs() < 1e-12,
            "{f:?}"
        );
        // Constraints, by the independent acceleration pass: the stuck foot does not
        // accelerate, the sliding one does not accelerate vertically.
        accelerations(&model, &mut ws, &config, &v, &qdd);
        let acc = |c: usize, ws: &Workspace| {
            let k = &model.contacts[c];
            point_acceleration(&ws.pose[k.link], &ws.twist[k.link], &ws.accel[k.link], &k.point)
        };
        assert!(acc(r, &ws).norm() < 1e-9, "stuck foot accelerates {:?}", acc(r, &ws));
        assert!(
            acc(l, &ws).z.abs() < 1e-9,
            "sliding foot leaves the ground {:?}",
            acc(l, &ws)
        );
        // Newton's law for the whole robot: m a_com = Σ ground forces + m g.
        let m = model.total_mass();
        let lhs = com_acceleration(&model, &ws) * m;
        let rhs = forces[r] + forces[l] + model.gravity * m;
        assert!((lhs - rhs).norm() < 1e-9 * m * 9.81, "μ {mu}: {lhs:?} vs {rhs:?}");
    }
}

#[test]
fn zero_friction_sliding_puts_no_horizontal_force_and_matches_a_free_normal_contact() {
    let (model, mut ws, config, v, tau) = scene();
    let [r, l] = jumping::feet(&model).unwrap();
    let slides = [r, l].map(|c| Slide {
        contact: c,
        direction: Vector3::x(),
        friction: 0.0,
    });
    frictional_forward_dynamics(&model, &mut ws, &config, &v, &tau, &[], &slides).unwrap();
    let mut forces = vec![Vector3::zeros(); 2];
    ground_forces(&model, &ws, &[], &slides, &mut forces);
    let qdd = ws.qdd.as_slice().to_vec();
    accelerations(&model, &mut ws, &config, &v, &qdd);
    let a = com_acceleration(&model, &ws);
    assert!(a.x.abs() < 1e-9 && a.y.abs() < 1e-9, "{a:?}");
    assert!(forces.iter().all(|f| f.x == 0.0 && f.y == 0.0));
    // The direction does not matter without friction.
    let flipped = slides.map(|s| Slide {
        direction: -s.direction,
        ..s
    });
    let again = frictional_forward_dynamics(&model, &mut ws, &config, &v, &tau, &[], &flipped)
        .unwrap()
        .clone();
    for (x, y) in again.iter().zip(&qdd) {
        assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()));
    }
}

#[test]
fn a_sliding_impact_stops_the_normal_velocity_and_limits_the_tangential_impulse() {
    let (model, mut ws, config, mut v, _) = scene();
    let [r, l] = jumping::feet(&model).unwrap();
    // A downward, sideways root velocity: both feet hit the ground moving.
    v[3] += 0.3;
    v[5] -= 1.0;
    let mu = 0.2;
    let v0 = v.clone();
    let slides = [r, l].map(|c| Slide {
        contact: c,
        direction: Vector3::x(),
        friction: mu,
    });
    frictional_plastic_impact(&model, &mut ws, &config, &mut v, &[], &slides).unwrap();
    let mut impulse = vec![Vector3::zeros(); 2];
    ground_forces(&model, &ws, &[], &slides, &mut impulse);
    pamkit::multibody::forward_velocity(&model, &mut ws, &config, &v);
    for (c, p) in [r, l].iter().zip(&impulse) {
        let k = &model.contacts[*c];
        let vz = point_velocity(&ws.pose[k.link], &ws.twist[k.link], &k.point).z;
        assert!(vz.abs() < 1e-12, "normal velocity after impact {vz}");
        assert!(p.z > 0.0 && (p.x + mu * p.z).abs() < 1e-12, "{p:?}");
    }
    // Kinetic energy never grows in an impact.
    let ke = |v: &[f64], ws: &mut Workspace| {
        pamkit::multibody::forward_velocity(&model, ws, &config, v);
        pamkit::multibody::kinetic_energy(&model, ws)
    };
    assert!(ke(&v, &mut ws) <= ke(&v0, &mut ws));
}
