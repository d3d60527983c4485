//! Evaluating the model and forward dynamics in a workspace allocates nothing
//! (a counting global allocator checks it).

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
fn update_and_forward_dynamics_do_not_allocate() {
    for name in xjoint::presets::names() {
        let robot = xjoint::presets::load(name).unwrap();
        let n = robot.n_joints();
        let mut ws = robot.workspace();
        let alpha: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64).sin()).collect();
        let alpha_dot = vec![0.3; n];
        let tensions = vec![15.0; robot.n_cables()];
        let f_ext = [1.0, -2.0];
        let mut acc = vec![0.0; n];
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..10 {
            robot.update(&mut ws, &alpha, &alpha_dot).unwrap();
            robot.forward_dynamics_in(&mut ws, &tensions, Some(&f_ext), &mut acc).unwrap();
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(after - before, 0, "{name}: allocations in the hot path");
    }
}
