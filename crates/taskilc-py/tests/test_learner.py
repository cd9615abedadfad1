"""The learning loop stepped from Python: the same trials as a run, and a learning law
written in Python in place of eq. 3."""

import numpy as np
import pytest

import taskilc


def test_learner_steps_the_run():
    exp = taskilc.Experiment.preset("lissajous")
    run = exp.run(trials=4)
    learner = exp.learner()
    assert learner.trials_done == 0
    assert np.array_equal(learner.feedforward, np.zeros((exp.samples, 2)))
    for n in range(1, 5):
        trial = learner.run_trial()
        assert trial.trial == n == learner.trials_done
        assert trial.metrics == run.metrics[n - 1]
        assert np.array_equal(trial.q, run.trials[n - 1].q)


def test_feedforward_round_trip():
    """A feedforward read out, and set into a fresh learner, gives the same next trial."""
    exp = taskilc.Experiment.preset("lissajous")
    first = exp.learner()
    for _ in range(3):
        first.run_trial()
    v3 = first.feedforward
    fourth = first.run_trial()
    warm = exp.learner()
    warm.feedforward = v3
    assert np.array_equal(warm.feedforward, v3)
    again = warm.run_trial()
    assert np.array_equal(again.x, fourth.x)
    assert np.array_equal(again.v, v3)
    # a list of lists is an array too
    warm.feedforward = v3.tolist()
    assert np.array_equal(warm.feedforward, v3)


def test_python_law_equals_eq3():
    """Eq. 3 written in Python, v_{n+1} = v_n - Phi dxdot_n, replaces the built-in law each
    trial and reproduces the built-in run's errors."""
    exp = taskilc.Experiment.preset("lissajous")
    phi = float(next(p["value"] for p in exp.parameters if p["path"] == "learning.phi"))
    builtin = exp.run(trials=5)
    learner = exp.learner()
    for n in range(5):
        trial = learner.run_trial()
        mine = trial.v - phi * trial.dxdot
        np.testing.assert_allclose(learner.feedforward, mine, rtol=0, atol=1e-15)
        learner.feedforward = mine
        assert trial.metrics["rms_error_m"] == pytest.approx(
            builtin.metrics[n]["rms_error_m"], rel=1e-12
        )


def test_a_different_law_learns_differently():
    """A PD-type law, v_{n+1} = v_n - Phi dxdot_n - Gamma dx_n, written in Python: a law the
    library does not have, on the same arm; it learns, and not as eq. 3 does."""
    exp = taskilc.Experiment.preset("lissajous")
    learner = exp.learner()
    errors = []
    for _ in range(8):
        trial = learner.run_trial()
        errors.append(trial.metrics["rms_error_m"])
        learner.feedforward = trial.v - 8.0 * trial.dxdot - 10.0 * trial.dx
    assert errors[-1] < 0.05 * errors[0]
    d_type = [m["rms_error_m"] for m in exp.run(trials=8).metrics]
    assert errors[0] == d_type[0] and errors[1] != d_type[1]


def test_force_correction_with_contact():
    exp = taskilc.Experiment.preset("handwriting-circle")
    learner = exp.learner()
    assert np.array_equal(learner.force_correction_n, np.zeros(exp.samples))
    trial = learner.run_trial()
    assert trial.lambda_n is not None
    assert np.array_equal(trial.force_correction_n, np.zeros(exp.samples))
    held = learner.force_correction_n
    assert not np.array_equal(held, trial.force_correction_n)
    # the next trial runs with what the learner holds
    assert np.array_equal(learner.run_trial().force_correction_n, held)
    assert taskilc.Experiment.preset("lissajous").learner().force_correction_n is None
