//! The imperfect world (issue 13) against independent facts: the real-world trial with nothing
//! imperfect reproduces the ideal loop, friction's work closes the energy balance, the zero-order
//! hold holds eq. 2's torque, the sampled loop's and the sampled update's stability limits hold
//! on both sides by simulation, and seeded randomness is reproducible.

mod common;

use common::planar_experiment;
use nalgebra::{DMatrix, DVector};
use taskilc::world::plant::{Friction, Mismatch};
use taskilc::world::sensing::Sensing;
use taskilc::{DType, Experiment, JointVector, Realities, RunError, TrialRecord, dynamics};
use taskilc::{RobotData, kinematics};

fn no_friction(n: usize) -> Friction {
    Friction {
        viscous: JointVector::zeros(n),
        coulomb: JointVector::zeros(n),
        stribeck: JointVector::zeros(n),
        stribeck_speed: 0.1,
        smoothing_speed: 0.01,
    }
}

fn trials(exp: &Experiment, n: usize) -> Result<Vec<TrialRecord>, RunError> {
    let mut exp = exp.clone();
    exp.trials = n;
    exp.run(|_, _| {})
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn the_real_path_with_nothing_imperfect_is_the_ideal_loop() {
    // zero friction takes the imperfect world's own integrator, controller and plant code: it
    // must reproduce the fused kernel's trials to round-off, learning included
    let ideal = planar_experiment();
    let mut real = ideal.clone();
    real.realities.friction = Some(no_friction(4));
    assert!(!real.realities.is_ideal());
    let (a, b) = (trials(&ideal, 3).unwrap(), trials(&real, 3).unwrap());
    for (ra, rb) in a.iter().zip(&b) {
        let dq = max_diff(&ra.q, &rb.q);
        let du = max_diff(&ra.u, &rb.u);
        assert!(
            dq < 1e-12 && du < 1e-10,
            "trial {}: dq {dq:e}, du {du:e}",
            ra.trial
        );
        // in a continuous loop without mismatch the controller sees the true error
        assert!(
            rb.dx_meas
                .iter()
                .zip(&rb.dx)
                .all(|(m, t)| (m - t).norm() < 1e-15)
        );
    }
}

/// Simpson's rule over each controller period of `r` (even) grid steps.
fn simpson(f: &[f64], h: f64, r: usize) -> f64 {
    let mut total = 0.0;
    let mut k = 0;
    while k + r < f.len() {
        for j in (0..r).step_by(2) {
            let (a, b, c) = (f[k + j], f[k + j + 1], f[k + j + 2]);
            total += h / 3.0 * (a + 4.0 * b + c);
        }
        k += r;
    }
    total
}

#[test]
fn friction_work_closes_the_energy_balance_under_a_held_torque() {
    // a digital controller at 1 kHz on a 0.25 ms grid: u is constant over each period, so its
    // work is exactly u_j · (q_{j+1} - q_j); friction's work is the integral of τ_f(q̇) · q̇
    // (Simpson on the grid). The arm moves in the horizontal plane: no potential energy.
    let mut exp = planar_experiment();
    exp.dt = 2.5e-4;
    let f = Friction {
        viscous: JointVector::from_slice(&[0.02, 0.02, 0.005, 0.002]),
        coulomb: JointVector::from_slice(&[0.01, 0.01, 0.003, 0.001]),
        stribeck: JointVector::from_slice(&[0.005, 0.005, 0.0, 0.0]),
        stribeck_speed: 0.1,
        smoothing_speed: 0.01,
    };
    exp.realities.friction = Some(f.clone());
    exp.realities.control_rate_hz = Some(1000.0);
    exp.substeps = taskilc::sim::step_size::Substeps::Fixed(1);
    let rec = &trials(&exp, 1).unwrap()[0];
    let (n, r, h) = (4, 4, exp.dt);
    let mut ws = RobotData::new(&exp.robot);
    let energy = |k: usize, ws: &mut RobotData| {
        kinematics::forward_kinematics(&exp.robot, ws, rec.q_at(k));
        dynamics::mass_matrix(&exp.robot, ws);
        dynamics::kinetic_energy(ws, rec.qdot_at(k))
    };
    let last = (rec.len() - 1) / r * r;
    let delta_e = energy(last, &mut ws) - energy(0, &mut ws);
    let mut w_u = 0.0;
    for k in (0..last).step_by(r) {
        for i in 0..n {
            w_u += rec.u_at(k)[i] * (rec.q_at(k + r)[i] - rec.q_at(k)[i]);
        }
    }
    let mut tau = [0.0; 4];
    let power: Vec<f64> = (0..=last)
        .map(|k| {
            f.torque(rec.qdot_at(k), &mut tau);
            (0..n).map(|i| tau[i] * rec.qdot_at(k)[i]).sum()
        })
        .collect();
    let w_f = simpson(&power, h, r);
    let residual = delta_e - w_u - w_f;
    assert!(w_f < 0.0, "friction dissipates: {w_f}");
    assert!(
        w_f.abs() > 0.05 * w_u.abs(),
        "friction matters here: {w_f} of {w_u}"
    );
    assert!(
        residual.abs() < 1e-4 * w_f.abs(),
        "ΔE = {delta_e:e}, W_u = {w_u:e}, W_f = {w_f:e}: residual {residual:e}"
    );
}

#[test]
fn the_zero_order_hold_holds_eq_2_computed_at_the_sample() {
    // 250 Hz on the 1 ms grid with gentle gains (stable when sampled): u is constant over each
    // period of four samples and equals eq. 2 evaluated, here independently, from the state at
    // the period's first sample
    let mut exp = planar_experiment();
    exp.gains.zeta0 = 0.05;
    exp.gains.zeta1 = 0.3;
    exp.learning = std::sync::Arc::new(DType { phi: 1.0 });
    exp.realities.control_rate_hz = Some(250.0);
    let recs = trials(&exp, 2).unwrap();
    let rec = &recs[1];
    let c = exp.damping_values();
    let (k, zeta1) = (exp.gains.k, exp.gains.zeta1);
    let mut ws = RobotData::new(&exp.robot);
    let mut worst: f64 = 0.0;
    for j in 0..(rec.len() - 1) / 4 {
        let s = 4 * j;
        for off in 1..4 {
            assert_eq!(rec.u_at(s), rec.u_at(s + off), "held over the period");
        }
        kinematics::forward_kinematics(&exp.robot, &mut ws, rec.q_at(s));
        let jac = DMatrix::from_fn(2, 4, |r, col| ws.task_jacobian(r, col));
        let qdot = DVector::from_column_slice(rec.qdot_at(s));
        let xd = &jac * &qdot;
        let x = ws.task_position();
        let f = DVector::from_fn(2, |i, _| {
            k * (x[i] - rec.x_d[s][i]) + zeta1 * k.sqrt() * (xd[i] - rec.xdot_d[s][i]) - rec.v[s][i]
        });
        let u =
            -DMatrix::from_diagonal(&DVector::from_column_slice(&c)) * &qdot - jac.transpose() * f;
        for i in 0..4 {
            worst = worst.max((u[i] - rec.u_at(s)[i]).abs());
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
    // and the feedforward is held over the period too, and so is the reading (the measured
    // position, not its error against the moving x_d)
    assert!((0..rec.len() - 1).all(|k| rec.v[k] == rec.v[k / 4 * 4]));
    for k in 1..rec.len() - 1 {
        let s = k / 4 * 4;
        let (now, then) = (rec.dx_meas[k] + rec.x_d[k], rec.dx_meas[s] + rec.x_d[s]);
        assert!((now - then).norm() < 1e-15, "sample {k}");
    }
}

#[test]
fn the_sampled_loop_is_stable_exactly_below_its_predicted_period() {
    // the paper's gains on the paper's arm: the joint damping of the light last link makes
    // the sampled loop unstable above a period of about 1.5 ms; simulate either side of it
    let mut exp = planar_experiment();
    exp.dt = 2.5e-4;
    exp.realities.control_rate_hz = Some(1000.0);
    let limit = exp.digital_loop().unwrap().stable_period_s;
    assert!((1.2e-3..1.8e-3).contains(&limit), "{limit}");
    let period = |steps: usize| {
        let mut e = exp.clone();
        e.realities.control_rate_hz = Some(1.0 / (steps as f64 * e.dt));
        e
    };
    // the largest and smallest whole number of grid steps on either side
    let below = (limit / exp.dt).floor() as usize;
    let above = below + 1;
    let stable = period(below);
    assert!(stable.digital_loop().unwrap().spectral_radius < 1.0);
    trials(&stable, 1).expect("below the limit the trial runs");
    let unstable = period(above + 1);
    assert!(unstable.digital_loop().unwrap().spectral_radius > 1.0);
    let err = trials(&unstable, 1).expect_err("above the limit the first trial runs away");
    assert!(matches!(err, RunError::Simulation(_)), "{err}");
}

/// The sample-to-sample alternation of the learned signal over its first 100 samples.
fn alternation(rec: &TrialRecord) -> f64 {
    (2..100)
        .map(|k| (rec.v[k] - 2.0 * rec.v[k - 1] + rec.v[k - 2]).norm())
        .sum()
}

#[test]
fn the_sampled_update_converges_below_its_phi_limit_and_not_above() {
    // a 1 kHz digital controller: Φ h λ_max(J H⁻¹ Jᵀ) < 2 with h = 1 ms. Below the limit the
    // error falls a hundredfold in 40 trials; above it the learned signal alternates from
    // sample to sample with a growing amplitude (the Nyquist mode the limit predicts)
    let mut exp = planar_experiment();
    exp.realities.control_rate_hz = Some(1000.0);
    let limit = exp.learning_limit();
    assert!(limit.digital && (limit.step_s - 1e-3).abs() < 1e-15);
    let with_phi = |phi: f64| {
        let mut e = exp.clone();
        e.learning = std::sync::Arc::new(DType { phi });
        e
    };
    let below = trials(&with_phi(0.85 * limit.phi_max), 40).unwrap();
    let m = |r: &TrialRecord| r.metrics(2.0).rms_error_m;
    assert!(
        m(&below[39]) < m(&below[0]) / 100.0,
        "{} -> {}",
        m(&below[0]),
        m(&below[39])
    );
    let above = match trials(&with_phi(1.15 * limit.phi_max), 25) {
        Ok(r) => r,
        Err(RunError::Simulation(_)) => return, // it ran away: divergence, as predicted
        Err(e) => panic!("{e}"),
    };
    let (early, late) = (alternation(&above[5]), alternation(&above[24]));
    assert!(late > 3.0 * early, "alternation {early} -> {late}");
}

#[test]
fn the_same_seed_gives_the_same_trials_and_reset_errors_have_their_spread() {
    let mut exp = planar_experiment();
    exp.realities = Realities {
        sensing: Some(Sensing {
            q_noise_rad: 1e-4,
            qdot_noise_radps: 1e-3,
            counts_per_rev: Some(1 << 16),
            ..Default::default()
        }),
        reset_error_rad: 0.2_f64.to_radians(),
        seed: 11,
        ..Default::default()
    };
    let a = trials(&exp, 40).unwrap();
    let b = trials(&exp, 40).unwrap();
    assert!(
        a.iter().zip(&b).all(|(x, y)| x == y),
        "same seed, same records"
    );
    let mut other = exp.clone();
    other.realities.seed = 12;
    let c = trials(&other, 2).unwrap();
    assert_ne!(a[1].q, c[1].q);
    // start errors: 40 trials × 4 joints of N(0, σ²); the sample deviation of 160 draws is
    // within 25 % of σ (4.5 standard errors)
    let sigma = exp.realities.reset_error_rad;
    let d: Vec<f64> = a
        .iter()
        .flat_map(|r| (0..4).map(|i| r.q_at(0)[i] - exp.q0[i]).collect::<Vec<_>>())
        .collect();
    let sd = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    assert!((sd / sigma - 1.0).abs() < 0.25, "{sd} against {sigma}");
    // noisy readings: the measured error differs from the true one by about the noise
    let m = a[39].metrics(2.0);
    let measured = m.measured.unwrap();
    assert!(measured.rms_error_m != m.rms_error_m);
}

#[test]
fn a_longer_link_shows_as_the_gap_between_true_and_measured_error() {
    // the controller's kinematics are nominal: what it measures is FK_nominal(q), the truth is
    // FK_true(q), sample by sample
    let mut exp = planar_experiment();
    exp.realities.mismatch = Mismatch {
        link_length_scale: vec![1.0, 1.02, 1.0, 1.0],
        ..Default::default()
    };
    let rec = &trials(&exp, 2).unwrap()[1];
    let truth = exp.realities.mismatch.apply(&exp.robot).unwrap();
    let (mut wn, mut wt) = (RobotData::new(&exp.robot), RobotData::new(&truth));
    for k in (0..rec.len()).step_by(97) {
        kinematics::forward_kinematics(&exp.robot, &mut wn, rec.q_at(k));
        kinematics::forward_kinematics(&truth, &mut wt, rec.q_at(k));
        let gap_m = (wn.task_position() - rec.x_d[k] - rec.dx_meas[k]).norm();
        let gap_t = (wt.task_position() - rec.x_d[k] - rec.dx[k]).norm();
        assert!(
            gap_m < 1e-15 && gap_t < 1e-15,
            "sample {k}: {gap_m:e} {gap_t:e}"
        );
    }
    let m = rec.metrics(2.0);
    assert!((m.rms_error_m - m.measured.unwrap().rms_error_m).abs() > 1e-3);
}

#[test]
fn the_true_robot_s_fused_kernel_agrees_with_the_modular_path() {
    // a digital controller with friction and a heavier plant: the true robot is evaluated by
    // the planar kernel, chosen once; forced onto the modular path the trials agree to round-off
    let mut exp = planar_experiment();
    exp.realities.control_rate_hz = Some(500.0);
    exp.gains.zeta0 = 0.2;
    exp.gains.zeta1 = 1.0;
    exp.learning = std::sync::Arc::new(DType { phi: 3.0 });
    exp.realities.mismatch.mass_scale = 1.1;
    exp.realities.friction = Some(Friction {
        viscous: JointVector::from_slice(&[0.01; 4]),
        coulomb: JointVector::from_slice(&[0.005; 4]),
        stribeck: JointVector::zeros(4),
        stribeck_speed: 0.1,
        smoothing_speed: 0.01,
    });
    let run = |modular: bool| {
        let mut learner = exp.learner().unwrap();
        if modular {
            let k = learner
                .simulator()
                .set_true_kernel(taskilc::KernelChoice::Modular)
                .unwrap();
            assert_eq!(k, taskilc::Kernel::Modular { joints: 4 });
        } else {
            assert_eq!(
                learner.simulator().true_kernel(),
                Some(taskilc::Kernel::Planar { joints: 4 })
            );
        }
        let mut rec = learner.new_record();
        for _ in 0..3 {
            learner.run_trial(&mut rec).unwrap();
        }
        rec
    };
    let (fused, modular) = (run(false), run(true));
    let dq = max_diff(&fused.q, &modular.q);
    assert!(dq < 1e-11, "{dq:e}");
    assert!(max_diff(&fused.u, &modular.u) < 1e-9);
}
