"""One vocabulary: the contact's arrays are named as the trial CSV's columns (lambda_n,
force_correction_n, pen_height_m) and λ_d as the experiment's contact.lambda_d_n; the names of
the previous release (Trial.lam, .sigma, .phi, .lam_d; force_feedforward; the log key
"lambda") still work for one release, each with a DeprecationWarning that points at the
caller's line, and give the same numbers."""

import warnings

import numpy as np
import pytest

import taskilc


@pytest.fixture(scope="module")
def contact():
    exp = taskilc.Experiment.preset("handwriting-circle")
    return exp, exp.run(trials=2, records="all")


def deprecated(call, old, new):
    """call() under a DeprecationWarning that names `old` and `new` and this file's line."""
    with pytest.warns(DeprecationWarning) as caught:
        value = call()
    assert len(caught) == 1, [str(w.message) for w in caught]
    message = str(caught[0].message)
    assert old in message and new in message, message
    # stacklevel: the warning is the caller's (this file), not taskilc's
    assert caught[0].filename == __file__, caught[0].filename
    return value


@pytest.mark.parametrize(
    "old, new",
    [
        ("lam", "lambda_n"),
        ("sigma", "force_correction_n"),
        ("phi", "pen_height_m"),
        ("lam_d", "lambda_d_n"),
    ],
)
def test_the_trials_old_names_warn_and_give_the_same_data(contact, old, new):
    exp, result = contact
    for trial in result.trials:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # the new names do not warn
            current = getattr(trial, new)
        assert current is not None
        before = deprecated(lambda: getattr(trial, old), f"Trial.{old}", f"Trial.{new}")
        if new == "lambda_d_n":
            assert before == current == exp.to_dict()["contact"]["lambda_d_n"]
        else:
            assert np.array_equal(before, current) and before.shape == (exp.samples,)
            # the CSV's column of that name
            assert np.array_equal(current, trial.to_dict()[new])
    # without contact: None by either name
    free = taskilc.Experiment.preset("lissajous").run(trials=1).trials[0]
    assert getattr(free, new) is None
    assert deprecated(lambda: getattr(free, old), f"Trial.{old}", f"Trial.{new}") is None


def test_the_old_names_raise_under_error_filters(contact):
    _, result = contact
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        with pytest.raises(DeprecationWarning, match="Trial.lam is deprecated"):
            result.trials[0].lam


def test_force_feedforward_is_force_correction_n(contact):
    exp, result = contact
    learner = exp.learner()
    learner.run_trial()
    old = deprecated(
        lambda: learner.force_feedforward,
        "Learner.force_feedforward",
        "Learner.force_correction_n",
    )
    assert np.array_equal(old, learner.force_correction_n)
    first = result.trials[0]
    log = {"t": first.t, "q": first.q, "qdot": first.qdot, "lambda_n": first.lambda_n}
    learned = exp.learn(log)
    assert np.array_equal(
        deprecated(
            lambda: learned.force_feedforward,
            "Learned.force_feedforward",
            "Learned.force_correction_n",
        ),
        learned.force_correction_n,
    )
    np.testing.assert_allclose(
        learned.force_correction_n, result.trials[1].force_correction_n, rtol=0, atol=1e-12
    )


def test_the_old_keyword_and_log_key_warn_and_do_the_same(contact, tmp_path):
    exp, result = contact
    second = result.trials[1]
    sigma = second.force_correction_n
    log = {"t": second.t, "q": second.q, "qdot": second.qdot, "lambda_n": second.lambda_n}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = exp.learn(log, second.v, force_correction_n=sigma, trial=2)
        positional = exp.learn(log, second.v, sigma, 2)
    old = deprecated(
        lambda: exp.learn(log, second.v, force_feedforward=sigma, trial=2),
        "Experiment.learn(force_feedforward=...)",
        "Experiment.learn(force_correction_n=...)",
    )
    for other in [old, positional]:
        assert np.array_equal(other.feedforward, new.feedforward)
        assert np.array_equal(other.force_correction_n, new.force_correction_n)
    # the log's old key for the contact force
    old_key = {k: v for k, v in log.items() if k != "lambda_n"} | {"lambda": second.lambda_n}
    by_old_key = deprecated(
        lambda: exp.learn(old_key, second.v, sigma, 2), "\"lambda\"", "\"lambda_n\""
    )
    assert np.array_equal(by_old_key.force_correction_n, new.force_correction_n)
    with pytest.raises(taskilc.ExperimentError, match="the contact force twice"):
        exp.learn(log | {"lambda": second.lambda_n}, second.v, sigma, 2)
    with pytest.raises(TypeError, match="force_correction_n and force_feedforward"):
        exp.learn(log, second.v, force_correction_n=sigma, force_feedforward=sigma)

    # the controller: by the new keyword, the old one, and set_feedforward's
    q, qdot = second.q[500], second.qdot[500]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tau = exp.controller(second.v, force_correction_n=sigma).torque(0.5, q, qdot)
    by_old = deprecated(
        lambda: exp.controller(second.v, force_feedforward=sigma),
        "Experiment.controller(force_feedforward=...)",
        "Experiment.controller(force_correction_n=...)",
    )
    assert np.array_equal(by_old.torque(0.5, q, qdot), tau)
    controller = exp.controller()
    deprecated(
        lambda: controller.set_feedforward(second.v, force_feedforward=sigma),
        "Controller.set_feedforward(force_feedforward=...)",
        "Controller.set_feedforward(force_correction_n=...)",
    )
    assert np.array_equal(controller.torque(0.5, q, qdot), tau)
    with pytest.raises(TypeError, match="force_correction_n and force_feedforward"):
        controller.set_feedforward(second.v, sigma, force_feedforward=sigma)
    # the file a feedforward is written to names the column as the trial CSV does
    path = new.write(tmp_path / "ff.csv")
    assert path.read_text().splitlines()[0] == "t,v_x,v_y,force_correction_n"
    old_file = tmp_path / "ff-old.csv"
    old_file.write_text(path.read_text().replace("force_correction_n\n", "sigma\n", 1))
    for file in [path, old_file]:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            from_file = exp.controller(file)
        assert np.array_equal(
            from_file.torque(0.5, q, qdot),
            exp.controller(new.feedforward, new.force_correction_n).torque(0.5, q, qdot),
        ), file
