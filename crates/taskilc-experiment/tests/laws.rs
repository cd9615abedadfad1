//! The learning laws of the field on the paper's arm, from experiment files: P, PD and the
//! model-based norm-optimal, gradient and inverse-model laws; their parameters validated as
//! every field is.

use taskilc::Experiment;
use taskilc_experiment::Override;

fn with(sets: &[&str]) -> Result<Experiment, String> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    taskilc_experiment::load(None, &overrides)
        .map(|l| l.experiment)
        .map_err(|e| e.to_string())
}

fn errors(exp: &Experiment) -> Vec<f64> {
    exp.run(|_, _| {})
        .unwrap()
        .iter()
        .map(|r| r.metrics(exp.motion.duration()).rms_error_m)
        .collect()
}

#[test]
fn norm_optimal_falls_every_trial_and_beats_the_d_law() {
    let d = errors(&with(&["learning.trials=10"]).unwrap());
    let n = errors(&with(&["learning.law=\"norm-optimal\"", "learning.trials=5"]).unwrap());
    for w in n.windows(2) {
        assert!(w[1] < w[0], "norm-optimal rose: {n:?}");
    }
    // the D-type law's 10-trial error within 3 trials
    assert!(n[2] < d[9], "norm-optimal {n:?} against D's {}", d[9]);
}

#[test]
fn gradient_with_auto_step_never_rises_and_inverse_converges_fast() {
    // on every experiment of the paper, ten trials each
    for name in [
        "lissajous",
        "lissajous-posture2",
        "triangle",
        "triangle-pi",
        "handwriting-circle",
    ] {
        let set = Override::parse("learning.law=gradient").unwrap();
        let source = taskilc_experiment::Source::preset(name).unwrap();
        let g = errors(&source.load(&[set]).unwrap().experiment);
        assert_eq!(g.len(), 10, "{name}");
        for w in g.windows(2) {
            assert!(w[1] <= w[0], "{name}: gradient rose: {g:?}");
        }
    }
    let i = errors(&with(&["learning.law=\"inverse\"", "learning.trials=5"]).unwrap());
    assert!(i[4] < 1e-2 * i[0], "inverse: {i:?}");
}

#[test]
fn p_and_pd_are_the_position_laws() {
    // PD with Φ_p = Ψ is the paper's PI law, to the bit
    let pd = errors(
        &with(&[
            "learning.law=\"PD\"",
            "learning.phi_p=4",
            "learning.trials=3",
        ])
        .unwrap(),
    );
    let pi =
        errors(&with(&["learning.law=\"PI\"", "learning.psi=4", "learning.trials=3"]).unwrap());
    assert_eq!(pd, pi);
    let p = with(&["learning.law=\"P\"", "learning.phi_p=20"]).unwrap();
    assert_eq!(p.learning.name(), "P");
    assert!(!p.learning.appendix_a());
}

#[test]
fn the_laws_parameters_are_refused_on_one_line() {
    for (sets, field) in [
        (vec!["learning.law=\"P\""], "phi_p"),
        (
            vec!["learning.law=\"inverse\"", "learning.beta=1.5"],
            "learning.beta",
        ),
        (
            vec!["learning.law=\"inverse\"", "learning.iterations=0"],
            "learning.iterations",
        ),
        (
            vec!["learning.law=\"gradient\"", "learning.beta=\"fast\""],
            "learning.beta",
        ),
        (
            vec!["learning.law=\"gradient\"", "learning.beta=-1"],
            "learning.beta",
        ),
        (
            vec!["learning.law=\"norm-optimal\"", "learning.r=0"],
            "learning.r",
        ),
        (
            vec!["learning.law=\"norm-optimal\"", "learning.q=[1, -1]"],
            "learning.q",
        ),
        (
            vec!["learning.law=\"norm-optimal\"", "learning.s=[1, 2, 3]"],
            "learning.s",
        ),
        (
            vec!["learning.law=\"norm-optimal\"", "learning.q=nan"],
            "learning.q",
        ),
        (vec!["learning.law=\"newton\""], "learning.law"),
    ] {
        let e = with(&sets).and_then(|e| e.check().map(|_| ()).map_err(|e| e.to_string()));
        let message = e.expect_err(&format!("{sets:?} accepted"));
        assert!(message.contains(field), "{sets:?}: {message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

#[test]
fn every_law_runs_in_every_world() {
    // the digital controller, noise, mismatch with friction, reset errors, saturation and the
    // pen held on the paper with force learning (eq. 27 unchanged): every law runs; the
    // model-based ones, learning on the nominal model, lower the error in three trials
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
    for world in [
        "rate-1000",
        "noise",
        "mismatch-friction",
        "reset-errors",
        "saturation",
        "handwriting-circle",
    ] {
        for law in ["P", "PD", "norm-optimal", "gradient", "inverse"] {
            let sets = [
                format!("learning.law=\"{law}\""),
                "learning.phi_p=4".to_string(),
                "learning.trials=3".to_string(),
            ];
            let overrides: Vec<Override> =
                sets.iter().map(|s| Override::parse(s).unwrap()).collect();
            let exp =
                taskilc_experiment::load(Some(&dir.join(format!("{world}.toml"))), &overrides)
                    .unwrap_or_else(|e| panic!("{world}, {law}: {e}"))
                    .experiment;
            let recs = exp
                .run(|_, _| {})
                .unwrap_or_else(|e| panic!("{world}, {law}: {e}"));
            let e: Vec<f64> = recs
                .iter()
                .map(|r| r.metrics(exp.motion.duration()).rms_error_m)
                .collect();
            assert!(e.iter().all(|x| x.is_finite()), "{world}, {law}: {e:?}");
            if exp.learning.model_based().is_some() {
                assert!(e[2] < e[0], "{world}, {law}: {e:?}");
            }
        }
    }
}

/// A model-based law is refused at load where the trial has no linear model (a pen that lifts,
/// a delayed sensor, a differenced velocity), on one line naming the law and the reason, as
/// every command that loads the file refuses it; the paper's laws run there.
#[test]
fn a_model_based_law_is_refused_at_load_where_there_is_no_linear_model() {
    for (preset, sets, reason) in [
        ("handwriting-word", vec![], "contact.lift"),
        ("rate-1000", vec!["sensing.delay_samples=1"], "delay"),
        (
            "rate-1000",
            vec!["sensing.velocity=\"difference\""],
            "velocity",
        ),
    ] {
        for law in ["norm-optimal", "gradient", "inverse"] {
            let mut all: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
            all.push(Override::parse(&format!("learning.law={law}")).unwrap());
            let source = taskilc_experiment::Source::preset(preset).unwrap();
            let message = source.load(&all).map(|_| ()).expect_err(preset).to_string();
            assert!(
                message.contains("learning.law") && message.contains(reason),
                "{preset} {law}: {message}"
            );
            assert_eq!(message.lines().count(), 1, "{message}");
        }
        let all: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let source = taskilc_experiment::Source::preset(preset).unwrap();
        assert!(source.load(&all).is_ok(), "{preset}: the D-type law");
    }
}
