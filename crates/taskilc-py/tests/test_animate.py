"""The animated player from Python: the same page and refusals as `taskilc animate`."""

import pytest

import taskilc


def test_animate_a_written_run(cli, tmp_path):
    folder = taskilc.Experiment.preset("lissajous").run(trials=2).write(tmp_path / "py")
    player = taskilc.animate(folder, gif=tmp_path / "learn.gif", trials="1,2")
    assert player == folder / "animation.html"
    page = player.read_text()
    assert 'id="taskilc-data"' in page and "https://" not in page
    assert (tmp_path / "learn.gif").read_bytes()[:6] == b"GIF89a"
    # the same page as the command line's from the same files
    cli("run", "lissajous", "--quiet", "--trials", 2, "--out", tmp_path / "cli")
    assert (tmp_path / "cli" / "animation.html").read_text() == page


def test_animate_refusals(tmp_path):
    with pytest.raises(taskilc.ExperimentError, match="not a run folder"):
        taskilc.animate(tmp_path)
    folder = taskilc.Experiment.preset("lissajous").run(trials=2, records="none").write(
        tmp_path / "bare"
    )
    with pytest.raises(taskilc.ExperimentError, match="kept no trial records"):
        taskilc.animate(folder)
    folder = taskilc.Experiment.preset("lissajous").run(trials=2).write(tmp_path / "two")
    with pytest.raises(taskilc.ExperimentError, match="trial 5 is not one of the 2 trials"):
        taskilc.animate(folder, gif=tmp_path / "x.gif", trials="5")
    assert not (tmp_path / "x.gif").exists()
