//! Nothing allocates inside a trial: a counting global allocator proves it for the RK4 step and
//! the trial loop (simulate, record, learn), free and constrained. Only allocations made on the
//! test's own thread while counting is on are counted, so the harness cannot disturb it.

use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn step_and_trial_loop_do_not_allocate() {
    // the counter works: a Vec allocates
    assert!(allocations(|| drop(std::hint::black_box(vec![1.0; 8]))) > 0);

    for exp in [
        taskilc::paper::lissajous(),
        taskilc::paper::handwriting_circle(),
        {
            let mut e = taskilc::paper::lissajous();
            e.robot = taskilc::Robot::planar4().without_planar_specialisation();
            e
        },
    ] {
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        let sim = learner.simulator();
        let mut s = sim.start();
        let n = allocations(|| {
            for k in 0..1000 {
                let v = (Vector2::new(0.01, 0.0), 0.0);
                sim.step(k as f64 * 1e-3, &mut s, v, v).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: the RK4 step allocated", exp.name);
        let n = allocations(|| {
            for _ in 0..3 {
                learner.run_trial(&mut rec).unwrap();
            }
        });
        assert_eq!(
            n, 0,
            "{}: the trial loop (simulate, record, learn) allocated",
            exp.name
        );
    }
}
