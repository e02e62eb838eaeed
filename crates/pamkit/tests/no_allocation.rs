//! The dynamics algorithms allocate nothing once their workspace exists (hot loops).

use pamkit::multibody::*;
use pamkit::robots::jumping;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn dynamics_do_not_allocate() {
    let model = jumping::model().unwrap();
    let mut ws = Workspace::new(&model);
    let config = jumping::crouch(&model, &mut ws, 0.8).unwrap();
    let feet = jumping::feet(&model).unwrap();
    let v: Vec<f64> = (0..model.nv).map(|k| 0.1 * k as f64).collect();
    let tau: Vec<f64> = (0..model.nv).map(|k| if k < 6 { 0.0 } else { 1.0 }).collect();
    let mut jb = nalgebra::DMatrix::zeros(6, model.nv);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..10 {
        rnea(&model, &mut ws, &config, &v, &tau, None);
        bias_forces(&model, &mut ws, &config, &v);
        mass_matrix(&model, &mut ws, &config);
        forward_dynamics(&model, &mut ws, &config, &v, &tau).unwrap();
        constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet).unwrap();
        constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet[..1]).unwrap();
        forward_acceleration(&model, &mut ws, &config, &v, &tau);
        body_jacobian(&model, &ws, 4, &mut jb);
        std::hint::black_box(com_acceleration(&model, &ws));
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "the dynamics allocated {} times", after - before);
}
