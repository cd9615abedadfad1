//! Nothing allocates inside a trial: a counting global allocator proves it for the RK4 step and
//! the trial loop (simulate, record, learn), free and constrained. Only allocations made on the
//! test's own thread while counting is on are counted, so the harness cannot disturb it.

mod common;

use nalgebra::Vector3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use taskilc::Kernel;
use taskilc::KernelChoice::{Auto, Modular};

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

    // every kernel: planar, turntable, spatial (planar4 seen as a spatial chain), and the
    // modular path free and constrained
    let planar4_spatial = {
        let mut e = common::paper("lissajous");
        e.robot = taskilc::Robot::planar4().without_planar_specialisation();
        e
    };
    for (exp, choice, kernel) in [
        (
            common::paper("lissajous"),
            Auto,
            Kernel::Planar { joints: 4 },
        ),
        (
            common::paper("handwriting-circle"),
            Auto,
            Kernel::Turntable { joints: 4 },
        ),
        (planar4_spatial.clone(), Auto, Kernel::Spatial { joints: 4 }),
        (planar4_spatial, Modular, Kernel::Modular { joints: 4 }),
        (
            common::paper("handwriting-circle"),
            Modular,
            Kernel::Modular { joints: 4 },
        ),
    ] {
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        let sim = learner.simulator();
        assert_eq!(sim.set_kernel(choice), Ok(kernel));
        let mut s = sim.start();
        let n = allocations(|| {
            for k in 0..1000 {
                let v = (Vector3::new(0.01, 0.0, 0.0), 0.0);
                sim.step(k as f64 * 1e-3, &mut s, v, v).unwrap();
            }
        });
        assert_eq!(n, 0, "{} ({kernel}): the RK4 step allocated", exp.name);
        let n = allocations(|| {
            for _ in 0..3 {
                learner.run_trial(&mut rec).unwrap();
            }
        });
        assert_eq!(
            n, 0,
            "{} ({kernel}): the trial loop (simulate, record, learn) allocated",
            exp.name
        );
    }
}
