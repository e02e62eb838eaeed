//! Design studies against physics and against a plain simulation.

use pamkit::design::*;
use pamkit::model::Robot;
use pamkit::sim::{SimWorkspace, simulate};

fn robot() -> Robot {
    Robot::jumping_robot().expect("built-in robot")
}

fn problem(k: f64, variables: Vec<DesignVariable>) -> DesignProblem {
    DesignProblem {
        base: study_jump(&robot(), k).expect("study jump"),
        variables,
        objective: Objective::JumpHeight,
        constraints: Constraints::default(),
    }
}

fn var(parameter: Parameter, group: JointGroup, bound: Bound) -> DesignVariable {
    DesignVariable {
        parameter,
        group,
        bound,
    }
}

#[test]
fn study_crouch_puts_the_torso_7_cm_up() {
    let job = study_jump(&robot(), 8200.0).unwrap();
    assert!((job.y0[2] - STUDY_TORSO_HEIGHT).abs() < 1e-9, "torso at {}", job.y0[2]);
}

#[test]
fn a_sweep_point_equals_a_plain_simulation() {
    let b = Bound::log(1e3, 1e6);
    let p = problem(1e6, vec![var(Parameter::TendonStiffness, JointGroup::All, b)]);
    let points = vec![vec![5e4]];
    let e = evaluate_all(&points, &|| p.scratch(), &|s, x| p.evaluate(s, x));
    // The same design by hand: every tendon at 5e4 N/m.
    let mut job = p.base.clone();
    for a in &mut job.robot.actuation.actuators {
        a.tendon_stiffness = 5e4;
    }
    let mut sw = SimWorkspace::new(&job.robot);
    let r = simulate(&job, &mut sw, false).unwrap();
    assert_eq!(e[0].jump_height, r.jump_height);
    assert_eq!(e[0].cost, -r.jump_height);
}

#[test]
fn a_flat_cam_jumps_like_the_pulley() {
    let r0 = Bound::linear(0.0, 0.08);
    let m = Bound::linear(-0.08, 0.08);
    let cam = problem(
        8200.0,
        vec![
            var(Parameter::CamR0, JointGroup::All, r0),
            var(Parameter::CamSlope, JointGroup::All, m),
        ],
    );
    let pulley = problem(
        8200.0,
        vec![var(Parameter::PulleyRadius, JointGroup::All, Bound::linear(0.01, 0.08))],
    );
    for r in [0.03, 0.045] {
        let a = cam.evaluate(&mut cam.scratch(), &[r, 0.0]);
        let b = pulley.evaluate(&mut pulley.scratch(), &[r]);
        assert!(a.lifted_off && b.lifted_off);
        assert!(
            (a.jump_height - b.jump_height).abs() < 1e-6 * b.jump_height.abs().max(1e-3),
            "r {r}: cam {} vs pulley {}",
            a.jump_height,
            b.jump_height
        );
    }
}

#[test]
fn stiffer_tendons_never_jump_lower_and_10_n_per_cm_does_not_lift_off() {
    let b = Bound::log(1e3, 1e6);
    let p = problem(1e6, vec![var(Parameter::TendonStiffness, JointGroup::All, b)]);
    let ks = grid_1d(&b, 7);
    let points: Vec<Vec<f64>> = ks.iter().map(|&k| vec![k]).collect();
    let e = evaluate_all(&points, &|| p.scratch(), &|s, x| p.evaluate(s, x));
    assert!(!e[0].lifted_off, "10 N/cm tendons must not lift off (thesis §6.3.1)");
    assert_eq!(e[0].cost, INFEASIBLE_COST);
    let lifted: Vec<&Evaluation> = e.iter().filter(|x| x.lifted_off).collect();
    assert!(lifted.len() >= 4);
    for w in lifted.windows(2) {
        assert!(
            w[1].jump_height >= w[0].jump_height - 1e-9,
            "{} then {}",
            w[0].jump_height,
            w[1].jump_height
        );
    }
}

#[test]
fn design_swarm_is_deterministic_across_thread_counts() {
    let p = problem(
        8200.0,
        vec![var(Parameter::PulleyRadius, JointGroup::All, Bound::linear(0.02, 0.07))],
    );
    let bounds: Vec<Bound> = p.variables.iter().map(|v| v.bound).collect();
    let settings = PsoSettings {
        particles: 8,
        iterations: 3,
        seed: 7,
        ..PsoSettings::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            pso_run(
                &settings,
                &bounds,
                None,
                &|| p.scratch(),
                &|s, x| p.evaluate(s, x).cost,
                |_| true,
            )
            .unwrap()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn an_event_found_at_the_start_of_a_step_does_not_stall_the_run() {
    // A cam design with the raw x0 force model that tips over on one pinned foot: at 0.6154 s
    // that foot's normal force sits within the located tolerance of the 2 %-of-weight floor at
    // the start of a step, and the event refinement used to return a zero-length step there,
    // forever (now `SimError::Stalled` after `MAX_STEPS` at worst, and the event is the step).
    use pamkit::design::studies::cam::CamStudy;
    use pamkit::muscle::{MeshSmooth, MuscleForce};
    use pamkit::sim::{EndCondition, MAX_STEPS};
    let mut setup = StudySetup::thesis(&robot());
    for a in &mut setup.robot.actuation.actuators {
        a.muscle.force = MuscleForce::MeshSmooth(MeshSmooth::new(false));
    }
    let p = CamStudy::problem(&setup).unwrap();
    let x = [
        0.07351343931838164,
        0.025829830128561757,
        0.009056145480719228,
        0.05021020172528794,
    ];
    let mut job = p.base.clone();
    apply_design(&p.base, &mut job, &p.variables, &x).unwrap();
    job.scenario.end = EndCondition::TimeLimit;
    job.scenario.time_limit = 0.616;
    let mut sw = SimWorkspace::new(&job.robot);
    let r = simulate(&job, &mut sw, false).unwrap();
    assert!(r.stats.steps + r.stats.rejected < MAX_STEPS / 4, "{:?}", r.stats);
    assert!(r.stats.min_step > 0.0, "a zero-length step was taken: {:?}", r.stats);
    assert!((r.end_time - 0.616).abs() < 1e-12, "ended at {} s", r.end_time);
}
