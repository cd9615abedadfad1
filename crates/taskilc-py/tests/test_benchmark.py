"""taskilc.benchmark: the command's leaderboard from Python, and a law written in Python
ranked in it from the 20-line example."""

import runpy

import pandas as pd
import pytest

import taskilc

SMALL = dict(tasks=["lissajous", "pen-word"], worlds=["ideal", "noise"], trials=4)


def test_the_built_in_laws_give_the_commands_leaderboard(cli, tmp_path):
    board = taskilc.benchmark(laws=["D", "norm-optimal"], **SMALL)
    cli("benchmark", "--tasks", "lissajous,pen-word", "--worlds", "ideal,noise",
        "--laws", "D,norm-optimal", "--trials", 4, "--quiet", "--out", tmp_path)
    pd.testing.assert_frame_equal(board, pd.read_csv(tmp_path / "leaderboard.csv"))


def test_a_python_law_enters_the_leaderboard_from_the_example(repo, tmp_path):
    example = runpy.run_path(str(repo / "examples" / "python" / "benchmark_law.py"))
    board = example["main"](str(tmp_path), tasks=["lissajous", "pen-word"], trials=6)
    mine = board[board.law == "steepest"].set_index(["task", "world"])
    # steepest descent with an exact line search on the model: the error falls every trial,
    # faster than the gradient law's half-the-monotone-limit step, and it is placed among the
    # built-in laws
    ok = mine.loc[("lissajous", "ideal")]
    assert ok.status == "ok" and ok.rises == 0 and ok.final_rms_m < 0.8 * ok.first_rms_m
    gradient = board[(board.law == "gradient") & (board.task == "lissajous") & (board.world == "ideal")]
    assert ok.final_rms_m < gradient.final_rms_m.item()
    assert 1 <= ok.place <= 8
    # a lifting pen has no linear model, nor runs in an imperfect world: not applicable
    assert (mine.loc["pen-word"].status == "not-applicable").all()
    assert set(board.law) == {"D", "PI", "P", "PD", "norm-optimal", "gradient", "inverse", "steepest"}
    written = pd.read_csv(tmp_path / "leaderboard.csv")
    pd.testing.assert_frame_equal(board, written)
    assert "| steepest |" in (tmp_path / "leaderboard.md").read_text()
    assert "steepest" in (tmp_path / "benchmark.html").read_text()
    assert (tmp_path / "figures" / "convergence-lissajous.png").stat().st_size > 10_000


def test_the_users_law_alone_and_refusals():
    alone = taskilc.benchmark(lambda e, v, c: v - 300.0 * c.apply_GT(e), name="g300",
                              laws=[], tasks=["lissajous"], worlds=["ideal"], trials=3)
    assert list(alone.law) == ["g300"] and alone.place.tolist() == [1]
    with pytest.raises(taskilc.ExperimentError, match="built-in"):
        taskilc.benchmark(lambda e, v, c: v, name="D", tasks=["lissajous"], trials=2)
    with pytest.raises(taskilc.ExperimentError, match="nope"):
        taskilc.benchmark(tasks=["nope"])
    with pytest.raises(taskilc.ExperimentError, match="trials"):
        taskilc.benchmark(trials=0)

    def broken(e, v, context):
        raise ValueError("my law is broken")

    with pytest.raises(ValueError, match="my law is broken"):
        taskilc.benchmark(broken, laws=[], tasks=["lissajous"], worlds=["ideal"], trials=3)


def test_the_public_arm_from_a_package_registry_learns(cli, tmp_path, monkeypatch):
    """Franka's Panda of example-robot-data (pip), the benchmark's seventh task: its URDF read,
    its cells run and ranked; the model-based law's error falls tenfold."""
    import sysconfig
    from pathlib import Path

    urdf = Path(sysconfig.get_paths()["purelib"]) / (
        "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf")
    if not urdf.is_file():
        pytest.skip("example-robot-data is not installed")
    monkeypatch.setenv("TASKILC_PANDA_URDF", str(urdf))
    cli("benchmark", "--tasks", "panda-circle", "--worlds", "ideal", "--laws", "D,norm-optimal",
        "--trials", 4, "--quiet", "--out", tmp_path)
    board = pd.read_csv(tmp_path / "leaderboard.csv").set_index("law")
    assert list(board.task.unique()) == ["panda-circle"]
    assert (board.status == "ok").all()
    assert board.loc["norm-optimal", "trials_to_tenfold"] <= 4
    assert board.loc["norm-optimal", "place"] == 1
