//! Nothing allocates inside a trial: a counting global allocator proves it for the RK4 step and
//! the trial loop (simulate, record, learn), free and constrained. Only allocations made on the
//! test's own thread while counting is on are counted, on that thread, so that neither the
//! harness nor another test counting at the same time can disturb it.

mod common;

use nalgebra::Vector3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use taskilc::Kernel;
use taskilc::KernelChoice::{Auto, Modular};

struct Counting;
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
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
    let before = ALLOCATIONS.with(|a| a.get());
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|a| a.get()) - before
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

#[test]
fn the_controller_tick_does_not_allocate() {
    for (name, rate) in [
        ("lissajous", None),
        ("rate-1000", None),
        ("handwriting-circle", Some("control.rate_hz=1000")),
        ("arm7-circle", None),
    ] {
        let o: Vec<_> = rate
            .iter()
            .map(|s| taskilc_experiment::Override::parse(s).unwrap())
            .collect();
        let exp = taskilc_experiment::Source::preset(name)
            .unwrap()
            .load(&o)
            .unwrap()
            .experiment;
        let mut ctrl = exp.controller().unwrap();
        ctrl.set_limits(taskilc::online::controller::SafetyLimits {
            torque_nm: Some(taskilc::JointVector::from_slice(&vec![
                5.0;
                exp.robot.dof()
            ])),
            feedforward_n: Some(3.0),
            tracking_error_m: Some(1.0),
        })
        .unwrap();
        let n = exp.robot.dof();
        let (q, qdot) = (exp.q0.to_vec(), vec![0.1; n]);
        let mut tau = vec![0.0; n];
        let mut nan = q.clone();
        nan[0] = f64::NAN;
        let count = allocations(|| {
            for k in 0..5000u64 {
                // on the grid, between samples, past the end, and refused readings
                let t = k as f64 * 0.000_7;
                let _ = ctrl.torque(t, &q, &qdot, &mut tau);
                let _ = ctrl.torque_at_tick(k, &q, &qdot, &mut tau);
                let _ = ctrl.torque(t, &nan, &qdot, &mut tau);
                let _ = ctrl.torque(t, &q[..n - 1], &qdot, &mut tau);
            }
        });
        assert_eq!(
            count, 0,
            "{name}: the controller tick allocated {count} times"
        );
    }
}

#[test]
fn the_linearisation_allocates_per_call_not_per_step() {
    // into a kept linearisation: its scratch only (16 allocations: the differentiated samples'
    // list, a few blocks' worth), not per step, per differentiated sample (151) or per sample
    // (3001); the exact one in the ideal world builds the general step's world besides (30)
    use taskilc::sim::LinearizeOptions;
    for name in ["lissajous", "handwriting-circle", "rate-1000"] {
        let exp = common::paper(name);
        let force = exp.force_learning().is_some();
        let mut learner = exp.learner().unwrap();
        let (v, sigma) = (
            learner.feedforward().to_vec(),
            learner.force_correction().to_vec(),
        );
        let sim = learner.simulator();
        let start = sim.start();
        for options in [LinearizeOptions::for_learning(), LinearizeOptions::exact()] {
            let mut lin = sim
                .linearize_with(1, &start, (&v, &sigma), force, &options)
                .unwrap();
            let n = allocations(|| {
                sim.linearize_into(&mut lin, 1, &start, (&v, &sigma), force, &options)
                    .unwrap();
            });
            assert!(
                n <= 40,
                "{name} ({options:?}): {n} allocations for {} samples",
                lin.plant.points()
            );
        }
    }
}
