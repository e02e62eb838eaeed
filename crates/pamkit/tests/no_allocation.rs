//! The dynamics and actuation algorithms allocate nothing once their buffers exist (hot loops).

// The counting allocator is the one place pamkit implements `GlobalAlloc`.
#![allow(unsafe_code)]

use pamkit::actuation::{ActuatorOutput, Switching, actuation_update};
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::multibody::*;
use pamkit::pneumatics::ValveSchedule;
use pamkit::robots::jumping;
use pamkit::transmission::{LinearCam, Transmission};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted (only the measuring test's thread is, so
    /// the test harness's own allocations on other threads never leak into a count).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: tests that measure it must not run at the same time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Counts this thread's allocations while alive. Declared after the `SERIAL` guard, it drops
/// first, so the harness's own work on this thread after the test (while another test already
/// measures) is not counted.
struct CountThisThread;

impl Drop for CountThisThread {
    fn drop(&mut self) {
        COUNTED.with(|c| c.set(false));
    }
}

fn count_this_thread() -> CountThisThread {
    COUNTED.with(|c| c.set(true));
    CountThisThread
}

#[test]
fn dynamics_and_actuation_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let _counting = count_this_thread();
    let model = jumping::model().unwrap();
    let mut ws = Workspace::new(&model);
    let config = jumping::crouch(&model, &mut ws, 0.8).unwrap();
    let feet = jumping::feet(&model).unwrap();
    let v: Vec<f64> = (0..model.nv).map(|k| 0.1 * k as f64).collect();
    let tau: Vec<f64> = (0..model.nv).map(|k| if k < 6 { 0.0 } else { 1.0 }).collect();
    let mut jb = nalgebra::DMatrix::zeros(6, model.nv);
    let mut act = parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in").unwrap();
    for a in &mut act.actuators {
        a.valve = ValveSchedule::window(0.0, 0.15).unwrap();
    }
    let cam: Transmission = LinearCam::new(0.013, 0.038, 0.55).unwrap().into();
    let masses: Vec<f64> = (0..4).map(|i| 3.0 * act.initial_muscle_mass(i)).collect();
    let mut out = vec![ActuatorOutput::default(); 4];
    let tank = act.initial_tank_mass();
    let mut vv = v.clone();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..10 {
        rnea(&model, &mut ws, &config, &v, &tau, None);
        bias_forces(&model, &mut ws, &config, &v);
        mass_matrix(&model, &mut ws, &config);
        forward_dynamics(&model, &mut ws, &config, &v, &tau).unwrap();
        constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet).unwrap();
        constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet[..1]).unwrap();
        let slide = Slide {
            contact: feet[1],
            direction: nalgebra::Vector3::x(),
            friction: 0.9,
        };
        frictional_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet[..1], &[slide]).unwrap();
        vv.copy_from_slice(&v);
        frictional_plastic_impact(&model, &mut ws, &config, &mut vv, &feet[..1], &[slide]).unwrap();
        forward_acceleration(&model, &mut ws, &config, &v, &tau);
        body_jacobian(&model, &ws, 4, &mut jb);
        std::hint::black_box(com_acceleration(&model, &ws));
        for t in [0.01, 0.1, 0.2] {
            for switching in [Switching::Hard, Switching::Sigmoid] {
                actuation_update(
                    &act, t, switching, tank, &masses, &[0.3; 4], &[0.1; 4], &[0.2; 4], &mut out,
                );
            }
        }
        std::hint::black_box(cam.state(-0.7));
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "the dynamics allocated {} times", after - before);
}

#[test]
fn a_design_evaluation_allocates_nothing_once_warm() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let _counting = count_this_thread();
    use pamkit::design::*;
    let robot = pamkit::model::Robot::jumping_robot().unwrap();
    let p = DesignProblem {
        base: study_jump(&robot, 8200.0).unwrap(),
        variables: vec![
            DesignVariable {
                parameter: Parameter::CamR0,
                group: JointGroup::Knees,
                bound: Bound::linear(0.0, 0.08),
            },
            DesignVariable {
                parameter: Parameter::CamSlope,
                group: JointGroup::Knees,
                bound: Bound::linear(-0.08, 0.08),
            },
            DesignVariable {
                parameter: Parameter::TendonStiffness,
                group: JointGroup::Hips,
                bound: Bound::log(1e3, 1e6),
            },
            DesignVariable {
                parameter: Parameter::HipOffset,
                group: JointGroup::All,
                bound: Bound::linear(-0.1, 0.1),
            },
        ],
        objective: Objective::JumpHeight,
        constraints: Constraints::default(),
    };
    let mut s = p.scratch();
    let designs = [
        [0.013, 0.038, 5e4, 0.01],
        [0.02, 0.01, 1e6, -0.02],
        [0.0, 0.05, 1e4, 0.0],
    ];
    for d in &designs {
        p.evaluate(&mut s, d);
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for d in &designs {
        std::hint::black_box(p.evaluate(&mut s, d));
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "a warm design evaluation allocated {} times",
        after - before
    );
}

#[test]
fn a_warm_coulomb_jump_allocates_nothing() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let _counting = count_this_thread();
    use pamkit::sim::*;
    let mono = pamkit::model::Robot::jumping_robot().unwrap();
    let bi = pamkit::model::Robot::jumping_biarticular().unwrap();
    let runs = [
        (&mono, Friction::Coulomb(0.0)),
        (&mono, Friction::Coulomb(0.9)),
        (&mono, Friction::Pinned),
        (&bi, Friction::Coulomb(0.9)),
    ];
    for (robot, friction) in runs {
        let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut sc = Scenario::default_jump(&names);
        sc.friction = friction;
        let job = prepare(robot, &sc).unwrap();
        let mut sw = SimWorkspace::new(&job.robot);
        let mut out = JumpResult::empty();
        simulate_into(&job, &mut sw, false, &mut out).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        simulate_into(&job, &mut sw, false, &mut out).unwrap();
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(out.feet.iter().any(|f| f.slip_time > 0.0) || friction == Friction::Pinned);
        assert_eq!(
            after - before,
            0,
            "{friction:?}, {} muscles: a warm jump allocated {} times",
            names.len(),
            after - before
        );
    }
}
