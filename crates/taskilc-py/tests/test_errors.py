"""Refusals are exceptions carrying the command line's one-line message and field path."""

import json

import numpy as np
import pytest

import taskilc


def cli_error(done):
    assert done.returncode in (2, 3), done
    line = done.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return done.returncode, line[len("error: ") :]


def test_bad_file_is_the_cli_message(cli, tmp_path, repo):
    text = (repo / "experiments" / "lissajous.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[learning]", "[learning]\nphi_typo = 1", 1))
    with pytest.raises(taskilc.ExperimentError) as caught:
        taskilc.Experiment.load(bad)
    code, message = cli_error(cli("run", bad, "--quiet", check=False))
    assert code == 2
    assert str(caught.value) == message
    assert caught.value.file == str(bad)
    assert "phi_typo" in caught.value.path or "phi_typo" in caught.value.reason
    assert caught.value.line is not None


def test_missing_file():
    with pytest.raises(taskilc.ExperimentError, match="no such file"):
        taskilc.Experiment.load("/nonexistent/experiment.toml")


def test_bad_override_is_the_cli_message(cli, tmp_path):
    exp = taskilc.Experiment.preset("lissajous")
    with pytest.raises(taskilc.ExperimentError) as caught:
        exp.with_params({"simulation.dt_s": -0.001})
    code, message = cli_error(
        cli("run", "lissajous", "--quiet", "--set", "simulation.dt_s=-0.001", "--out", tmp_path / "o", check=False)
    )
    assert code == 2 and str(caught.value) == message
    assert caught.value.path == "simulation.dt_s"
    assert caught.value.value == "-0.001"
    assert not (tmp_path / "o").exists()
    # an unknown field, a list position that does not exist
    with pytest.raises(taskilc.ExperimentError, match="learning.phii"):
        exp.with_params({"learning.phii": 1.0})
    with pytest.raises(taskilc.ExperimentError, match=r"q0_deg\[9\]"):
        exp.with_params({"initial.q0_deg[9]": 1.0})
    with pytest.raises(TypeError, match="learning.phi"):
        exp.with_params({"learning.phi": object()})


def test_unknown_preset():
    with pytest.raises(taskilc.ExperimentError, match="no such built-in experiment"):
        taskilc.Experiment.preset("nope")


def test_simulation_error_is_the_cli_message(cli, tmp_path):
    params = {"learning.phi": 1e6, "simulation.substeps": 1}
    exp = taskilc.Experiment.preset("lissajous").with_params(params)
    with pytest.raises(taskilc.SimulationError) as caught:
        exp.run(trials=3)
    sets = [a for k, v in params.items() for a in ("--set", f"{k}={v}")]
    code, message = cli_error(
        cli("run", "lissajous", "--quiet", "--trials", 3, *sets, "--out", tmp_path / "o", check=False)
    )
    assert code == 3 and str(caught.value) == message
    assert caught.value.trial >= 2
    # the trials before the stop are kept: the error's result, and the command line's folder,
    # both marked as stopped, with the same verdict
    before = caught.value.result
    assert len(before.metrics) == caught.value.trial - 1
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert before.summary["stopped"] == summary["stopped"]
    assert summary["stopped"]["trial"] == caught.value.trial
    assert summary["stopped"]["completed_trials"] == caught.value.trial - 1
    text = before.summary["verdict"]["text"]
    assert text == summary["verdict"]["text"]
    assert text.startswith(f"learning stopped in trial {caught.value.trial} at t = ")
    assert before.summary["verdict"]["converged"] is False


def test_simulation_error_in_the_first_trial_has_no_result():
    exp = taskilc.Experiment.preset("lissajous").with_params({"simulation.max_joint_speed_radps": 0.2})
    with pytest.raises(taskilc.SimulationError) as caught:
        exp.run(trials=3)
    assert caught.value.trial == 1 and caught.value.result is None


def test_bad_arguments():
    exp = taskilc.Experiment.preset("lissajous")
    with pytest.raises(taskilc.ExperimentError, match=r"records = \[1, 11\]: trial 11 is not one of the 10 trials"):
        exp.run(records=[1, 11])
    with pytest.raises(taskilc.ExperimentError, match='records = "two": "two" is not a trial number'):
        exp.run(records="two")
    with pytest.raises(taskilc.ExperimentError, match="q = .*has 3 entries, the robot has 4 joints"):
        exp.robot.mass_matrix([0.1, 0.2, 0.3])
    with pytest.raises(taskilc.ExperimentError, match=r"q\[2\] = NaN: must be finite"):
        exp.robot.jacobian([0.1, np.nan, 0.3, 0.4])
    learner = exp.learner()
    with pytest.raises(taskilc.ExperimentError, match=r"feedforward = an array of shape \[5, 2\]"):
        learner.feedforward = np.zeros((5, 2))
    v = np.zeros((exp.samples, 2))
    v[7, 1] = np.inf
    with pytest.raises(taskilc.ExperimentError, match=r"feedforward\[8\].*must be finite"):
        learner.feedforward = v
    # a refused feedforward leaves the one there
    assert np.array_equal(learner.feedforward, np.zeros((exp.samples, 2)))


def test_arguments_of_the_wrong_kind():
    exp = taskilc.Experiment.preset("lissajous")
    # a key that is not a field path, not silently another override
    with pytest.raises(taskilc.ExperimentError, match="is not a field path"):
        exp.with_params({"learning.phi=6.0#": 0})
    with pytest.raises(taskilc.ExperimentError, match="is not a field path"):
        exp.with_params({"": 1})
    with pytest.raises(TypeError, match="keys must be field paths"):
        exp.with_params({3: 1})
    with pytest.raises(taskilc.ExperimentError, match="trials = -1: must be at least 1"):
        exp.run(trials=-1)
    assert exp.run(trials=2, records=[]).trials == []
    with pytest.raises(taskilc.ExperimentError, match='records = "": '):
        exp.run(records="")
    robot = exp.robot
    with pytest.raises(taskilc.ExperimentError) as caught:
        robot.mass_matrix(np.zeros((2, 2)))
    assert str(caught.value) == (
        "<built-in lissajous>: q = array([[0., 0.], [0., 0.]]): must be a 1-D array of 4 numbers, not of shape [2, 2]"
    )
    with pytest.raises(taskilc.ExperimentError, match="q = None: is not an array of numbers"):
        robot.jacobian(None)
    with pytest.raises(taskilc.ExperimentError, match="must be real numbers, not complex"):
        robot.tool_position(np.zeros(4, dtype=complex))
    learner = exp.learner()
    with pytest.raises(taskilc.ExperimentError, match=r"feedforward = an array of shape \[3001\]"):
        learner.feedforward = np.zeros(exp.samples)
    with pytest.raises(taskilc.ExperimentError, match="jobs = -1: must be at least 1"):
        taskilc.sweep({"base": "lissajous", "grid": {"learning.phi": [4.0]}}, jobs=-1)


def test_from_dict_refusals_name_the_field_not_a_line():
    with pytest.raises(taskilc.ExperimentError) as caught:
        taskilc.Experiment.from_dict({"name": "x", "robot": {"kind": "planar", "lengths_m": "long"}})
    assert caught.value.file == "<dict>"
    assert caught.value.line is None and "(line" not in str(caught.value)
    with pytest.raises(TypeError, match="<dict>: keys must be strings"):
        taskilc.Experiment.from_dict({1: 2})
    with pytest.raises(TypeError, match="robot: keys must be strings"):
        taskilc.Experiment.from_dict({"robot": {1: 2}})


def test_write_refuses_a_folder_that_is_not_an_output(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    result = taskilc.Experiment.preset("lissajous").run(trials=1)
    with pytest.raises(OSError, match="is not an earlier taskilc output"):
        result.write(tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"
