"""Runs from Python give the command line's numbers, bit for bit."""

import csv
import json

import numpy as np
import pytest

import taskilc


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in row] for row in body])
    return header, data


def without_timing(summary):
    s = dict(summary)
    s.pop("timing")
    return s


@pytest.mark.parametrize(
    "name, trials",
    [
        ("lissajous", None),  # the paper's Fig. 3 experiment, every trial
        ("handwriting-circle", 3),  # contact: lambda_n, force_correction_n, pen_height_m
        ("noise-qfilter", 2),  # an imperfect world: measured position and velocity
        ("write-ilc", 2),  # text: pen_down
        ("handwriting-word", 2),  # pen lifts: contact_phase, the pen's metrics
    ],
)
def test_trials_equal_the_cli_csvs(cli, tmp_path, name, trials):
    args = ["run", name, "--quiet", "--records", "all", "--out", tmp_path / "cli"]
    if trials is not None:
        args += ["--trials", trials]
    cli(*args)
    result = taskilc.Experiment.preset(name).run(trials=trials)
    files = sorted((tmp_path / "cli").glob("trial-*.csv"))
    assert len(files) == len(result.trials) == (trials or 10)
    for path, trial in zip(files, result.trials):
        header, data = read_csv(path)
        assert header == trial.columns()
        table = trial.to_dict()
        for j, column in enumerate(header):
            # the CSV's shortest round-trip text reads back to the very same double
            assert np.array_equal(table[column], data[:, j]), (path.name, column)
        # the named arrays are the same numbers as the CSV's columns
        m = len(trial.task)
        assert np.array_equal(trial.t, data[:, 0])
        assert np.array_equal(trial.x, data[:, 1 : 1 + m])
        assert np.array_equal(trial.x_d, data[:, 1 + m : 1 + 2 * m])
        dof = trial.q.shape[1]
        start = 1 + 3 * m
        assert np.array_equal(trial.q, data[:, start : start + dof])
        assert np.array_equal(trial.xdot, data[:, 1 + 2 * m : 1 + 3 * m])
        assert np.array_equal(trial.qdot, data[:, start + dof : start + 2 * dof])
        assert np.array_equal(trial.v, data[:, start + 2 * dof : start + 2 * dof + m])
        assert np.array_equal(trial.u, data[:, start + 2 * dof + m : start + 3 * dof + m])
        # the errors are the differences of the named signals
        assert np.array_equal(trial.dx, trial.x - trial.x_d)
        assert np.array_equal(trial.dxdot, trial.xdot - trial.xdot_d)
        if trial.lambda_n is not None:
            # the contact's arrays are named as the CSV's columns
            for column in ["lambda_n", "force_correction_n", "pen_height_m"]:
                assert np.array_equal(getattr(trial, column), table[column]), column
        if trial.contact_phase is not None:
            assert np.array_equal(trial.contact_phase, table["contact_phase"] == 1.0)
            assert not trial.contact_phase.all() and trial.contact_phase[0]
            assert np.all(trial.lambda_n[~trial.contact_phase] == 0.0)
        if trial.x_meas is not None:
            assert np.array_equal(trial.x_meas[:, 0], table[f"{trial.task[0]}_meas"])
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_timing(result.summary) == without_timing(summary)
    assert result.metrics == summary["trials"]


def test_shapes_and_units():
    exp = taskilc.Experiment.preset("lissajous")
    result = exp.run(trials=2)
    trial = result.trials[0]
    n = exp.samples
    assert trial.t.shape == (n,) and trial.t.dtype == np.float64
    for name in ["x", "x_d", "xdot", "xdot_d", "dx", "dxdot", "v"]:
        assert getattr(trial, name).shape == (n, 2), name
    for name in ["q", "qdot", "u"]:
        assert getattr(trial, name).shape == (n, 4), name
    assert trial.lambda_n is None and trial.force_correction_n is None and trial.x_meas is None
    assert trial.pen_height_m is None and trial.lambda_d_n is None
    np.testing.assert_array_equal(trial.dx, trial.x - trial.x_d)
    assert trial.t[1] - trial.t[0] == pytest.approx(exp.dt)
    # the first trial starts from the experiment's posture, in radians
    np.testing.assert_array_equal(trial.q[0], exp.robot.q0)


def test_records_kept():
    exp = taskilc.Experiment.preset("lissajous")
    kept = exp.run(trials=4, records=[1, 4])
    assert [t.trial for t in kept.trials] == [1, 4]
    assert len(kept.metrics) == 4
    assert kept.trial(4).trial == 4
    with pytest.raises(KeyError, match="trial 2 was not kept"):
        kept.trial(2)
    assert [t.trial for t in exp.run(trials=3, records="last").trials] == [3]
    assert exp.run(trials=2, records="none").trials == []
    # keeping fewer records changes no number
    full = exp.run(trials=4)
    assert full.metrics == kept.metrics
    np.testing.assert_array_equal(full.trials[3].q, kept.trial(4).q)


def test_metrics_to_pandas():
    pandas = pytest.importorskip("pandas")
    result = taskilc.Experiment.preset("handwriting-circle").run(trials=2)
    frame = result.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame["trial"]) == [1, 2]
    assert list(frame["rms_error_m"]) == [m["rms_error_m"] for m in result.metrics]
    assert "rms_force_error_n" in frame.columns
    trial = result.trials[1].to_pandas()
    assert list(trial.columns) == result.trials[1].columns()
    assert len(trial) == len(result.trials[1])


def test_write_gives_the_cli_files(cli, tmp_path):
    result = taskilc.Experiment.preset("triangle").run(trials=2)
    folder = result.write(tmp_path / "py")
    cli("run", "triangle", "--quiet", "--trials", 2, "--out", tmp_path / "cli")
    for name in ["trial-01.csv", "trial-02.csv"]:
        assert (folder / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    py_summary = json.loads((folder / "summary.json").read_text())
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_timing(py_summary) == without_timing(cli_summary)
