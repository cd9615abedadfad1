//! The integration step and the trial loop do not allocate: a counting global allocator proves
//! it. (One test in this binary, so that no other test allocates on another thread meanwhile.)

use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_and_trial_loop_do_not_allocate() {
    let exp = taskilc::paper::lissajous();
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();

    // the counter works: a Vec allocates
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let v: Vec<f64> = std::hint::black_box(vec![1.0; 8]);
    assert!(
        ALLOCATIONS.load(Ordering::Relaxed) > before,
        "allocation not counted"
    );
    drop(v);

    let sim = learner.simulator();
    let mut s = sim.start();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..1000 {
        let v = (Vector2::new(0.01, 0.0), 0.0);
        sim.step(k as f64 * 1e-3, &mut s, v, v).unwrap();
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed),
        before,
        "the RK4 step allocated"
    );

    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..3 {
        learner.run_trial(&mut rec).unwrap();
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed),
        before,
        "the trial loop (simulate, record, learn) allocated"
    );
}
