//! An experiment built in code, with no file, gets the same data, figures and report as one
//! loaded from a file: the output and report crates take the core's types and a `Metadata`.

use taskilc_output::{Metadata, Run};

#[test]
fn an_experiment_without_a_file_writes_the_files_of_a_run() {
    // any Experiment value will do: this one is the built-in's, checked again as code would
    let loaded = taskilc_experiment::preset("triangle").expect("a built-in experiment");
    let mut exp = loaded.experiment.clone();
    exp.trials = 3;
    let integration = exp.check().expect("a valid experiment");
    let metadata = Metadata::in_code("triangle, built in code", &exp, &integration);
    let outcome =
        taskilc_output::stream_trials(&exp, integration, &|_| true, |_, _| Ok(())).expect("runs");
    let run = Run {
        experiment: &exp,
        integration,
        metadata: &metadata,
        outcome: &outcome,
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    taskilc_output::write_data(dir.path(), &run).expect("summary.json and the CSVs");
    let stems = taskilc_report::figures::write_figures(dir.path(), &run).expect("the figures");
    let html = taskilc_report::html::run::report_html(&run, &stems, false, None);

    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(summary["source"], "triangle, built in code");
    assert_eq!(summary["parameters"], serde_json::json!({}));
    assert_eq!(summary["trials"].as_array().map(Vec::len), Some(3));
    for file in [
        "trial-01.csv",
        "trial-03.csv",
        "paths.png",
        "paths.svg",
        "convergence.svg",
    ] {
        assert!(dir.path().join(file).is_file(), "{file}");
    }
    // no description: the report and the figures are titled by the experiment's name
    assert!(html.contains(&format!("<h1>{}</h1>", exp.name)), "{html}");
    assert!(html.contains("triangle, built in code"));

    // the same trials as the loaded file's, to the bit
    let mut from_file = taskilc_experiment::Source::preset("triangle")
        .and_then(|s| s.load(&[taskilc_experiment::Override::trials(3)]))
        .expect("the built-in file");
    let file_outcome = taskilc_output::stream_trials(
        &from_file.experiment,
        from_file.integration,
        &|_| true,
        |_, _| Ok(()),
    )
    .expect("runs");
    from_file.description.clear();
    let file_metadata = from_file.metadata();
    let file_summary = taskilc_output::summary_json(&Run {
        experiment: &from_file.experiment,
        integration: from_file.integration,
        metadata: &file_metadata,
        outcome: &file_outcome,
    });
    let strip = |mut v: serde_json::Value| {
        let o = v.as_object_mut().expect("an object");
        for key in [
            "timing",
            "source",
            "parameters",
            "derived",
            "reconstructed",
            "overrides",
        ] {
            o.remove(key);
        }
        v
    };
    assert_eq!(strip(summary), strip(file_summary));
}
