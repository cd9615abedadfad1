fn main() {
    let e = taskilc::paper::handwriting_circle();
    println!(
        "phi0 {:?} q0 {:?}",
        e.start_constraint_value(),
        e.q0.iter().map(|q| q.to_degrees()).collect::<Vec<_>>()
    );
    println!("damping {:?}", e.damping_values());
    let ws = e.start_workspace();
    for i in 0..4 {
        println!(
            "H {:?}",
            (0..4).map(|j| ws.mass_matrix(i, j)).collect::<Vec<_>>()
        );
    }
    let t = e.motion.duration();
    let st = std::time::Instant::now();
    let r = e.run(|_, _| {}).unwrap();
    println!("{:.1} ms", st.elapsed().as_secs_f64() * 1e3);
    for rec in &r {
        let m = rec.metrics(t);
        let c = m.contact.unwrap();
        println!(
            "trial {} rms {:.3e} force {:.3e} viol {:.2e} minh {:.4} minl {:.3} at {:.3} lift {:?}",
            m.trial,
            m.rms_error_m,
            c.rms_force_error_n,
            c.max_constraint_violation_m,
            c.min_joint_height_m,
            c.min_lambda_n,
            c.min_lambda_t_s,
            c.first_lift_off_t_s
        );
    }
}
