"""taskilc.sweep gives the command line's results table."""

import pandas
import pytest

import taskilc

SWEEP = """base = "lissajous"
trials = 3

[grid]
"learning.phi" = [2.0, 8.0, 1e6]
"""


def test_sweep_equals_the_cli_results(cli, tmp_path):
    path = tmp_path / "phi.toml"
    path.write_text(SWEEP)
    cli("sweep", path, "--quiet", "--out", tmp_path / "out")
    expected = pandas.read_csv(tmp_path / "out" / "results.csv")
    table = taskilc.sweep(path, jobs=2)
    pandas.testing.assert_frame_equal(table, expected)
    assert list(table["learning.phi"].unique()) == [2.0, 8.0, 1e6]
    # the unstable gain fails in its case and the sweep goes on
    assert set(table["status"]) == {"ok", "failed"}


def test_sweep_from_a_dict():
    table = taskilc.sweep(
        {"base": "lissajous", "trials": 2, "grid": {"learning.phi": [4.0, 8.0]}}, jobs=1
    )
    assert len(table) == 4
    assert list(table["trial"]) == [1, 2, 1, 2]


def test_bad_sweeps():
    with pytest.raises(taskilc.ExperimentError, match="cannot read the sweep file"):
        taskilc.sweep("/nonexistent/sweep.toml")
    with pytest.raises(taskilc.ExperimentError, match="jobs = 0"):
        taskilc.sweep({"base": "lissajous", "grid": {"learning.phi": [4.0]}}, jobs=0)
    with pytest.raises(taskilc.ExperimentError, match="learning.phii"):
        taskilc.sweep({"base": "lissajous", "grid": {"learning.phii": [4.0]}})
