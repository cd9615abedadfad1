//! `learning.law` is a sweepable field: a sweep over the field's laws runs each case as the
//! run of the same file with the same override does, the model-based laws included, and a
//! certifying sweep says in the case's row why a model-based law has no certificate.

use taskilc_experiment::Override;

const LAWS: [&str; 5] = ["D", "PD", "norm-optimal", "gradient", "inverse"];

/// The rows of a sweep's results.csv as (law, trial, rms error, certificate cell).
fn sweep(text: &str) -> Vec<(String, usize, f64, String)> {
    let dir = tempfile::tempdir().unwrap();
    let sweep = taskilc_sweep::Sweep::parse(text, "s.toml", dir.path()).unwrap();
    taskilc_sweep::run_all(&sweep, dir.path(), Some(2), &|_, _| {}).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (law, trial, rms) = (col("learning.law"), col("trial"), col("rms_error_m"));
    let certificate = header.iter().position(|h| *h == "certificate");
    csv.lines()
        .skip(1)
        .map(|l| {
            // the certificate's reason is quoted and holds commas: the columns before it are plain
            let cells: Vec<&str> = l.split(',').collect();
            (
                cells[law].to_string(),
                cells[trial].parse().unwrap(),
                cells[rms].parse().unwrap(),
                certificate.map_or(String::new(), |c| cells[c..].join(",")),
            )
        })
        .collect()
}

#[test]
fn a_sweep_over_the_laws_runs_each_as_its_run() {
    let rows = sweep(
        "base = \"lissajous\"\ntrials = 4\n[set]\n\"learning.phi_p\" = 5.0\n[grid]\n\"learning.law\" = [\"D\", \"PD\", \"norm-optimal\", \"gradient\", \"inverse\"]\n",
    );
    assert_eq!(rows.len(), LAWS.len() * 4);
    let last = |law: &str| {
        rows.iter()
            .find(|r| r.0 == law && r.1 == 4)
            .unwrap_or_else(|| panic!("{law}"))
            .2
    };
    for law in LAWS {
        let overrides = [
            Override::parse(&format!("learning.law={law}")).unwrap(),
            Override::parse("learning.phi_p=5.0").unwrap(),
            Override::parse("learning.trials=4").unwrap(),
        ];
        let exp = taskilc_experiment::Source::preset("lissajous")
            .unwrap()
            .load(&overrides)
            .unwrap()
            .experiment;
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        let mut rms = 0.0;
        for _ in 0..4 {
            rms = learner.run_trial(&mut rec).unwrap().rms_error_m;
        }
        assert_eq!(last(law), rms, "{law}: the sweep's case against its run");
    }
    // the model-based laws far below the D-type law after four trials
    assert!(last("norm-optimal") < 0.01 * last("D"));
    assert!(last("inverse") < 0.05 * last("D"));
}

#[test]
fn a_certifying_sweep_says_why_a_model_based_law_has_no_certificate() {
    let rows = sweep(
        "base = \"lissajous\"\ntrials = 2\ncertify = true\n[grid]\n\"learning.law\" = [\"D\", \"gradient\"]\n",
    );
    let cell = |law: &str| &rows.iter().find(|r| r.0 == law && r.1 == 2).unwrap().3;
    assert!(cell("D").starts_with("asymptotic"), "{}", cell("D"));
    assert!(
        cell("gradient").contains("refused") && cell("gradient").contains("model-based"),
        "{}",
        cell("gradient")
    );
}
