"""The notebook displays: each object's `_repr_html_` holds what it should (a run's verdict,
table and player; an experiment's parameters with their provenance; a robot's chain and its
dynamics at q(0); a certificate's numbers), the player and the figures are the bytes the
command line writes, a one-line `__repr__`; progress and the interrupt button on long runs;
a refusal that reads as one line in IPython."""

import html
import re
import threading
import _thread

import numpy as np
import pytest

import taskilc


@pytest.fixture(scope="module")
def run_all():
    return taskilc.Experiment.preset("lissajous").run(records="all")


def srcdoc(page_html: str) -> str:
    m = re.search(r'<iframe class="taskilc-player"[^>]* srcdoc="([^"]*)"', page_html)
    assert m, "no player iframe"
    return html.unescape(m.group(1))


def test_a_result_shows_its_verdict_table_and_the_players_page(run_all, cli, tmp_path):
    shown = run_all._repr_html_()
    assert "learning converged" in shown
    # one row per trial, with the error of each
    for m in run_all.metrics:
        assert f'<td class="taskilc-l">{m["trial"]}</td>' in shown
    assert shown.count("<tr>") >= len(run_all.metrics) + 1
    # the player inline is the page `taskilc run` writes, byte for byte
    cli("run", "lissajous", "--quiet", "--records", "all", "--out", tmp_path / "run")
    written = (tmp_path / "run" / "animation.html").read_text()
    assert srcdoc(shown) == written == run_all.player_html()
    assert "<script" not in shown.split("srcdoc=")[0]  # no script of the display's own


def test_figures_are_the_command_lines_svgs_and_save_as_svg_and_png(run_all, cli, tmp_path):
    cli("run", "lissajous", "--quiet", "--records", "all", "--out", tmp_path / "run")
    assert run_all.figures == [
        "paths", "path-panels", "position", "velocity", "joints", "convergence",
    ]
    for name in run_all.figures:
        fig = run_all.figure(name)
        assert isinstance(fig, taskilc.Figure)
        assert fig._repr_svg_() == (tmp_path / "run" / f"{name}.svg").read_text(), name
    fig = run_all.figure("paths")
    assert fig.save(tmp_path / "p.svg") == str(tmp_path / "p.svg")
    assert (tmp_path / "p.svg").read_text() == fig.svg
    fig.save(tmp_path / "p.png")
    png = (tmp_path / "p.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert png == (tmp_path / "run" / "paths.png").read_bytes()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
    with pytest.raises(ValueError, match=r"\.svg or \.png"):
        fig.save(tmp_path / "p.pdf")
    assert not (tmp_path / "p.pdf").exists()


def test_a_figure_that_is_not_one_is_refused_naming_those_there_are(run_all):
    with pytest.raises(taskilc.ExperimentError) as e:
        run_all.figure("force")  # no contact in this run
    assert e.value.path == "figure" and e.value.value == "force"
    assert "paths, path-panels" in str(e.value)
    contact = taskilc.Experiment.preset("handwriting-circle").run(trials=2, records="all")
    assert "force" in contact.figures and "side" in contact.figures
    assert contact.figure("force").svg.startswith("<svg")


def test_a_run_without_records_says_how_to_see_the_player():
    r = taskilc.Experiment.preset("lissajous").run(trials=2, records="none")
    shown = r._repr_html_()
    assert "<iframe" not in shown and "records=" in shown
    with pytest.raises(taskilc.ExperimentError, match="kept no trial records"):
        r.player_html()
    # the convergence needs no records
    assert r.figure("convergence").svg.startswith("<svg")
    with pytest.raises(taskilc.ExperimentError, match="no trial records"):
        r.figure("paths")


def test_a_trial_shows_its_metrics_and_its_path(run_all):
    t = run_all.trials[-1]
    shown = t._repr_html_()
    assert f"taskilc.Trial {t.trial}" in shown and "<svg" in shown and "<polyline" in shown
    assert "rms_error_m" in shown


def test_an_experiment_shows_its_parameters_with_their_provenance():
    exp = taskilc.Experiment.preset("lissajous").with_params({"learning.phi": 6.0})
    shown = exp._repr_html_()
    for p in exp.parameters:
        assert html.escape(p["path"]) in shown
    origins = {p["origin"] for p in exp.parameters}
    assert "override" in origins
    for origin in origins - {""}:
        assert f">{origin}</span>" in shown
    assert "learning.phi=6.0" in shown or "learning.phi=6" in shown


def test_a_robot_shows_its_chain_and_its_dynamics_at_q0(repo):
    exp = taskilc.Experiment.preset("lissajous")
    robot = exp.robot
    chain = robot.chain()
    assert len(chain["joints"]) == robot.dof
    assert abs(sum(j["mass_kg"] for j in chain["joints"]) - robot.total_mass) < 1e-12
    shown = robot._repr_html_()
    H = robot.mass_matrix(robot.q0)
    # the displayed H is H(q0), entry by entry as shown (4 significant digits)
    from taskilc._display import num
    for x in H.ravel():
        assert f"<td>{num(x)}</td>" in shown
    assert "the chain, base to tip" in shown
    # a robot from a file, with armature and damping: their columns appear
    mj = taskilc.Robot.from_mjcf(repo / "experiments" / "robots" / "arm7.xml")
    shown = mj._repr_html_()
    assert "armature (kg m²)" in shown
    for name in mj.joint_names:
        assert html.escape(name) in shown


def test_a_certificate_is_a_dict_that_shows_its_numbers():
    c = taskilc.Experiment.preset("lissajous").certify(predict=3, boundary=False, robustness=False)
    assert isinstance(c, dict) and isinstance(c, taskilc.Certificate)
    assert c["spectral_radius"] > 0
    shown = c._repr_html_()
    from taskilc._display import num
    assert num(c["spectral_radius"], 6) in shown
    assert "predicted RMS" in shown
    assert "\n" not in repr(c)


def test_every_repr_is_one_line(run_all):
    exp = taskilc.Experiment.preset("lissajous")
    for obj in [run_all, run_all.trials[0], exp, exp.robot, run_all.figure("paths")]:
        text = repr(obj)
        assert "\n" not in text and text.startswith("<taskilc."), text


def test_a_progress_callable_sees_each_trial():
    seen = []
    taskilc.Experiment.preset("lissajous").run(trials=4, progress=lambda n, total: seen.append((n, total)))
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]


def test_progress_true_draws_a_bar_on_stderr(capsys):
    taskilc.Experiment.preset("lissajous").run(trials=3, progress=True)
    err = capsys.readouterr().err
    assert "lissajous" in err and "3/3" in err


def test_an_error_in_the_progress_callback_is_raised_as_itself():
    def bad(n, total):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        taskilc.Experiment.preset("lissajous").run(trials=3, progress=bad)


def test_an_interrupt_leaves_the_trials_that_finished():
    def stop_at_3(n, total):
        if n == 3:
            raise KeyboardInterrupt

    with pytest.raises(taskilc.Interrupted) as e:
        taskilc.Experiment.preset("lissajous").run(trials=10, records="all", progress=stop_at_3)
    assert isinstance(e.value, KeyboardInterrupt)
    r = e.value.result
    assert len(r.metrics) == 3 and [t.trial for t in r.trials] == [1, 2, 3]
    full = taskilc.Experiment.preset("lissajous").run(trials=3)
    assert [m["rms_error_m"] for m in r.metrics] == [m["rms_error_m"] for m in full.metrics]
    assert "interrupted after 3 of 10 trials" in str(e.value)
    assert "interrupted: 3 of 10" in r._repr_html_()


def test_the_interrupt_signal_stops_a_long_run_between_trials():
    # what the kernel's interrupt button does: SIGINT to the main thread, mid-run
    timer = threading.Timer(0.3, _thread.interrupt_main)
    exp = taskilc.Experiment.preset("lissajous")
    timer.start()
    try:
        with pytest.raises(taskilc.Interrupted) as e:
            exp.run(trials=2000, records="first,last")
    finally:
        timer.cancel()
    r = e.value.result
    assert 1 <= len(r.metrics) < 2000
    # the last trial that finished is kept, for the player
    assert r.trials[-1].trial == len(r.metrics)


def test_the_interrupt_button_while_a_python_law_runs_is_an_interrupt():
    # the law runs between trials, on the main thread: the interrupt lands in it
    calls = []

    def law(e, v, context):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return v

    with pytest.raises(taskilc.Interrupted) as e:
        taskilc.Experiment.preset("lissajous").run(trials=10, law=law)
    assert len(e.value.result.metrics) == 2


def test_an_interrupt_after_the_last_trial_leaves_the_run_whole():
    def stop_at_end(n, total):
        if n == total:
            raise KeyboardInterrupt

    r = taskilc.Experiment.preset("lissajous").run(trials=3, progress=stop_at_end)
    assert len(r.metrics) == 3


def test_a_refusal_reads_as_one_line_in_ipython():
    with pytest.raises(taskilc.ExperimentError) as e:
        taskilc.Experiment.preset("lissajous").with_params({"learning.phi": "six"})
    lines = e.value._render_traceback_()
    assert lines[0].startswith("ExperimentError: <built-in lissajous>: learning.phi")
    assert len(lines) == 2 and "test_display.py" in lines[1]
    assert not any("panicked" in l or "RUST_BACKTRACE" in l for l in lines)
