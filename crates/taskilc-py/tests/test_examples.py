"""The examples in examples/python run and draw what they say."""

import runpy
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")


def test_fig3(repo, tmp_path):
    out = tmp_path / "fig3.png"
    done = subprocess.run(
        [sys.executable, repo / "examples" / "python" / "fig3_lissajous.py", out],
        capture_output=True, text=True, check=True,
    )
    assert out.stat().st_size > 10_000
    assert "at trial 10" in done.stdout


def test_own_learning_law(repo, tmp_path):
    module = runpy.run_path(str(repo / "examples" / "python" / "own_learning_law.py"))
    eq3, mine = module["main"](str(tmp_path / "law.png"), trials=8)
    assert (tmp_path / "law.png").stat().st_size > 10_000
    assert eq3[0] == mine[0]  # the same first trial, v_1 = 0
    assert mine[-1] < 0.1 * mine[0] and eq3[-1] < 0.1 * eq3[0]
