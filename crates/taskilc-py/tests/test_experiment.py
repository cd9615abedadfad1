"""Experiments are read, overridden and written back as the command line reads them."""

import json
import sys

import pytest

import taskilc


def test_presets_and_properties():
    names = taskilc.presets()
    assert "lissajous" in names and "handwriting-circle" in names
    exp = taskilc.Experiment.preset("lissajous")
    assert exp.name == "lissajous"
    assert exp.source == "<built-in lissajous>"
    assert exp.trials == 10
    assert exp.robot.dof == 4 and exp.robot.task == ["x", "y"]
    assert exp.duration == 2.0 and exp.dt == 1e-3
    assert exp.samples == 3001  # T = 2 s and the 1 s hold at 1 ms
    phi = [p for p in exp.parameters if p["path"] == "learning.phi"]
    assert phi and float(phi[0]["value"]) > 0


def test_load_equals_preset(repo):
    loaded = taskilc.Experiment.load(repo / "experiments" / "lissajous.toml")
    preset = taskilc.Experiment.preset("lissajous")
    assert loaded.run(trials=2).metrics == preset.run(trials=2).metrics


def test_with_params_is_the_cli_set(cli, tmp_path):
    exp = taskilc.Experiment.preset("lissajous").with_params(
        {"learning.phi": 6.0, "initial.q0_deg[2]": 70}
    )
    assert exp.overrides == ["learning.phi=6.0", "initial.q0_deg[2]=70"]
    summary = exp.run(trials=2).summary
    assert summary["parameters"]["learning.phi"] == 6.0
    assert summary["parameters"]["initial.q0_deg"][1] == 70
    cli(
        "run", "lissajous", "--quiet", "--trials", 2, "--set", "learning.phi=6.0",
        "--set", "initial.q0_deg[2]=70", "--out", tmp_path,
    )
    cli_summary = json.loads((tmp_path / "summary.json").read_text())
    for s in (summary, cli_summary):
        s.pop("timing")
    assert summary == cli_summary


def test_to_toml_round_trip():
    exp = taskilc.Experiment.preset("triangle-pi").with_params({"learning.phi": 3.5})
    again = taskilc.Experiment.from_toml(exp.to_toml())
    assert again.run(trials=3).metrics == exp.run(trials=3).metrics


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib is Python 3.11's")
def test_from_dict_equals_the_file(repo):
    import tomllib

    text = (repo / "experiments" / "triangle.toml").read_text()
    d = tomllib.loads(text)
    assert taskilc.Experiment.from_dict(d).run(trials=2).metrics == (
        taskilc.Experiment.from_toml(text).run(trials=2).metrics
    )
    assert taskilc.Experiment.from_dict(taskilc.Experiment.from_toml(text).to_dict()).trials == 10


def test_validate_returns_the_warnings():
    exp = taskilc.Experiment.preset("lissajous").with_params({"learning.phi": 40.0})
    warnings = exp.validate()
    assert warnings == exp.warnings
    assert any("phi" in w.lower() or "Φ" in w for w in warnings), warnings
    assert taskilc.Experiment.preset("lissajous").validate() == []


def test_files_are_found_from_the_experiment(repo, tmp_path, monkeypatch):
    """An experiment that names a URDF file finds it beside the file it was loaded from, and
    from_toml finds it in base_dir, after the working folder changes."""
    path = repo / "experiments" / "lissajous-urdf.toml"
    exp = taskilc.Experiment.load(path)
    monkeypatch.chdir(tmp_path)
    assert exp.run(trials=2).metrics == exp.with_params({"learning.trials": 2}).run().metrics
    again = taskilc.Experiment.from_toml(exp.to_toml(), base_dir=repo / "experiments")
    assert again.run(trials=2).metrics == exp.run(trials=2).metrics
    with pytest.raises(taskilc.ExperimentError, match="URDF"):
        taskilc.Experiment.from_toml(exp.to_toml())
