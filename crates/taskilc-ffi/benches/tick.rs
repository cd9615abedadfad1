//! One controller tick: the core's `Controller::torque` for the paper's planar arm and the
//! seven-joint URDF arm, and the same through the C ABI (`taskilc_controller_torque`, called
//! as C would), so the ABI's cost per tick is the difference.
//!
//!     cargo bench -p taskilc-ffi --bench tick

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskilc_ffi::*;

fn tick(c: &mut Criterion) {
    let mut group = c.benchmark_group("tick");
    for name in ["rate-1000", "arm7-circle"] {
        let exp = taskilc_experiment::preset(name).unwrap().experiment;
        let n = exp.robot.dof();
        let q = exp.q0.to_vec();
        let qdot = vec![0.05; n];
        let mut u = vec![0.0; n];
        let mut ctrl = exp.controller().unwrap();
        let mut k = 0u64;
        group.bench_function(format!("{name}: Controller::torque ({n} joints)"), |b| {
            b.iter(|| {
                k = (k + 1) % 3000;
                ctrl.torque_at_tick(black_box(k), black_box(&q), black_box(&qdot), &mut u)
                    .unwrap();
                u[0]
            })
        });
        let cname = std::ffi::CString::new(name).unwrap();
        let c_ctrl = unsafe { taskilc_controller_from_preset(cname.as_ptr()) };
        assert!(!c_ctrl.is_null());
        let period = unsafe { taskilc_controller_period_s(c_ctrl) };
        let mut k = 0u64;
        group.bench_function(
            format!("{name}: taskilc_controller_torque ({n} joints)"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % 3000;
                    let status = unsafe {
                        taskilc_controller_torque(
                            c_ctrl,
                            black_box(k as f64 * period),
                            black_box(q.as_ptr()),
                            black_box(qdot.as_ptr()),
                            n,
                            u.as_mut_ptr(),
                        )
                    };
                    assert_eq!(status, TaskilcStatus::TaskilcOk);
                    u[0]
                })
            },
        );
        unsafe { taskilc_controller_free(c_ctrl) };
    }
    group.finish();
}

criterion_group!(benches, tick);
criterion_main!(benches);
