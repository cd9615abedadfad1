//! The imperfect world's tables in experiment files: each field reaches the core, each bad
//! value is refused on one line naming the field and value, and the core refuses the same
//! experiment built in code with the same words.

use taskilc_experiment::{InputError, parse};

const LISSAJOUS: &str = include_str!("../../../experiments/lissajous.toml");

fn with(extra: &str) -> String {
    let cut = LISSAJOUS.find("[provenance]").unwrap();
    format!("{}{extra}\n", &LISSAJOUS[..cut])
}

fn with_control(line: &str) -> String {
    LISSAJOUS.replacen("zeta1 = 2.0", &format!("{line}\nzeta1 = 2.0"), 1)
}

fn refusal(text: &str) -> InputError {
    parse(text, "my.toml").expect_err("must be refused")
}

#[test]
fn every_table_reaches_the_core() {
    let text = format!(
        "seed = 42\n{}",
        with(
            r#"
[plant]
mass_scale = 1.2
link_length_scale = [1.0, 1.0, 1.01, 1.0]
payload_kg = 0.05
viscous_nms = [0.01, 0.01, 0.002, 0.001]
coulomb_nm = 0.002
stribeck_nm = 0.001
torque_limit_nm = 5.0

[sensing]
q_noise_deg = 0.01
encoder_counts_per_rev = 65536
velocity = "difference"
velocity_cutoff_hz = 100.0
delay_samples = 1

[trials]
reset_error_deg = 0.05
repeating_torque_nm = 0.01
random_torque_nm = [0.0, 0.0, 0.001, 0.001]
"#
        )
        .replacen(
            "trials = 10",
            "trials = 10\nforgetting = 0.01\nlearn_until = \"T\"\n[learning.q_filter]\norder = 2\ncutoff_hz = 40.0",
            1
        )
    );
    let text = text.replacen("zeta1 = 2.0", "zeta1 = 2.0\nrate_hz = 500.0", 1);
    let exp = parse(&text, "x.toml").unwrap().experiment;
    let r = &exp.realities;
    assert_eq!(r.seed, 42);
    assert_eq!(r.mismatch.mass_scale, 1.2);
    assert_eq!(r.mismatch.link_length_scale, vec![1.0, 1.0, 1.01, 1.0]);
    assert_eq!(r.mismatch.payload_kg, 0.05);
    let f = r.friction.as_ref().unwrap();
    assert_eq!(
        (f.viscous[2], f.coulomb[3], f.stribeck[0]),
        (0.002, 0.002, 0.001)
    );
    assert_eq!(r.torque_limit.unwrap().to_vec(), vec![5.0; 4]);
    let s = r.sensing.unwrap();
    assert!((s.q_noise_rad - 0.01_f64.to_radians()).abs() < 1e-18);
    assert_eq!((s.counts_per_rev, s.delay_samples), (Some(65536), 1));
    assert_eq!(r.control_rate_hz, Some(500.0));
    assert_eq!(r.controller_period(exp.dt), Some(2));
    assert!((r.reset_error_rad - 0.05_f64.to_radians()).abs() < 1e-18);
    let d = r.disturbance.as_ref().unwrap();
    assert_eq!((d.repeating_nm[0], d.random_nm[2]), (0.01, 0.001));
    let o = exp.learning_options;
    assert_eq!(o.forgetting, 0.01);
    assert_eq!(o.learn_until, taskilc::learning::LearnUntil::Motion);
    assert_eq!(o.q_filter.unwrap().cutoff_hz, 40.0);
    // and the file runs: ten trials, learning
    let mut exp = exp;
    exp.trials = 3;
    let recs = exp.run(|_, _| {}).unwrap();
    assert!(recs[2].metrics(2.0).rms_error_m < recs[0].metrics(2.0).rms_error_m);
    assert!(!recs[0].dx_meas.is_empty());
}

#[test]
fn bad_values_are_refused_naming_field_and_value() {
    let cases: Vec<(String, &str, &str, &str)> = vec![
        (
            with("[sensing]\nq_noise_deg = -0.5"),
            "sensing.q_noise_deg",
            "-0.5",
            "zero or positive",
        ),
        (
            with("[learning.q_filter]\norder = 2\ncutoff_hz = 600.0"),
            "learning.q_filter.cutoff_hz",
            "600",
            "below the Nyquist frequency 500 Hz",
        ),
        (
            with_control("rate_hz = 300.0"),
            "control.rate_hz",
            "300",
            "not a whole number",
        ),
        (
            with_control("rate_hz = 2000.0"),
            "control.rate_hz",
            "2000",
            "faster than the simulation grid",
        ),
        (
            with("[plant]\nmass_scale = 0.0"),
            "plant.mass_scale",
            "0",
            "must be positive",
        ),
        (
            with("[plant]\nlink_length_scale = [1.0, 1.0]"),
            "plant.link_length_scale",
            "[1, 1]",
            "has 2 entries, the robot has 4 joints",
        ),
        (
            with("[plant]\nviscous_nms = [0.1, -0.1, 0.0, 0.0]"),
            "plant.viscous_nms[2]",
            "-0.1",
            "zero or positive",
        ),
        (
            with("[plant]\ntorque_limit_nm = 0.0"),
            "plant.torque_limit_nm[1]",
            "0",
            "must be positive",
        ),
        (
            with("[sensing]\nvelocity = \"difference\"\nqdot_noise_radps = 0.1"),
            "sensing.qdot_noise_radps",
            "0.1",
            "velocity = \"exact\" only",
        ),
        (
            with("[sensing]\nvelocity = \"difference\"\nvelocity_cutoff_hz = 800.0"),
            "sensing.velocity_cutoff_hz",
            "800",
            "Nyquist",
        ),
        (
            with("[sensing]\ndelay_samples = 100"),
            "sensing.delay_samples",
            "100",
            "more than the limit",
        ),
        (
            with("[sensing]\nencoder_counts_per_rev = 1"),
            "sensing.encoder_counts_per_rev",
            "1",
            "at least 2",
        ),
        (
            with("[trials]\nreset_error_deg = -1.0"),
            "trials.reset_error_deg",
            "-1",
            "zero or positive",
        ),
        (
            with("[trials]\nrandom_torque_nm = 0.1\ndisturbance_bandwidth_hz = 0.0"),
            "trials.disturbance_bandwidth_hz",
            "0",
            "must be positive",
        ),
        (
            LISSAJOUS.replacen("trials = 10", "trials = 10\nforgetting = 1.0", 1),
            "learning.forgetting",
            "1",
            "below 1",
        ),
        (
            with("[learning.q_filter]\norder = 9\ncutoff_hz = 10.0"),
            "learning.q_filter.order",
            "9",
            "1 to 8",
        ),
        (
            with("[sensing]\nvelocity_cutoff_hz = 50.0"),
            "sensing.velocity_cutoff_hz",
            "50",
            "velocity = \"difference\" only",
        ),
        (
            with_control("rate_hz = 0.25"),
            "control.rate_hz",
            "0.25",
            "longer than the trial",
        ),
        (
            with("[trials]\nreset_error_deg = 20.0"),
            "trials.reset_error_deg",
            "20",
            "at most 10",
        ),
        (
            with("[plant]\nsmoothing_speed_radps = -1.0"),
            "plant.smoothing_speed_radps",
            "-1",
            "must be positive",
        ),
        (
            with("[trials]\ndisturbance_bandwidth_hz = -1.0"),
            "trials.disturbance_bandwidth_hz",
            "-1",
            "must be positive",
        ),
    ];
    for (text, path, value, reason) in cases {
        let e = refusal(&text);
        assert_eq!((e.path.as_str(), e.value.as_str()), (path, value), "{e}");
        assert!(e.reason.contains(reason), "{reason:?} not in {e}");
        assert_eq!(e.to_string().lines().count(), 1, "{e}");
    }
    // infinity is "no limit" for a joint's torque
    let exp = parse(
        &with("[plant]\ntorque_limit_nm = [1.0, inf, inf, inf]"),
        "x.toml",
    )
    .unwrap()
    .experiment;
    assert_eq!(exp.realities.torque_limit.unwrap()[1], f64::INFINITY);
    // the schema's own refusals: an unknown field, a word that is not an option
    let e = refusal(&with("[plant]\nmass_scal = 1.1"));
    assert!(e.to_string().contains("mass_scal"), "{e}");
    let e = refusal(&LISSAJOUS.replacen("trials = 10", "trials = 10\nlearn_until = \"later\"", 1));
    assert!(e.to_string().contains("later"), "{e}");
}

#[test]
fn the_core_refuses_the_same_experiment_built_in_code_with_the_same_words() {
    let file = refusal(&with("[sensing]\nq_noise_deg = -0.5"));
    let mut exp = parse(LISSAJOUS, "x").unwrap().experiment;
    exp.realities.sensing = Some(taskilc::world::sensing::Sensing {
        q_noise_rad: (-0.5_f64).to_radians(),
        ..Default::default()
    });
    let core = exp.validate().expect_err("refused");
    assert_eq!(
        (file.path, file.value, file.reason),
        (core.path, core.value, core.reason)
    );
    let file = refusal(&with_control("rate_hz = 300.0"));
    let mut exp = parse(LISSAJOUS, "x").unwrap().experiment;
    exp.realities.control_rate_hz = Some(300.0);
    let core = exp.validate().expect_err("refused");
    assert_eq!(
        (file.path, file.value, file.reason),
        (core.path, core.value, core.reason)
    );
}
