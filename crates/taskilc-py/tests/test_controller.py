"""The real-robot pieces from Python: the controller's torque is the simulated digital
controller's, learning from a log is the learner's, and refusals are exceptions."""

import numpy as np
import pytest

import taskilc


def simulated(name="rate-1000", trials=2):
    exp = taskilc.Experiment.preset(name)
    return exp, exp.run(trials=trials)


def test_controller_torques_are_the_simulators():
    exp, result = simulated()
    first, second = result.trials
    controller = exp.controller(feedforward=second.v)  # what trial 2 ran with
    for k in range(0, len(second), 7):
        tau = controller.torque_at_tick(k, second.q[k], second.qdot[k])
        assert np.array_equal(tau, second.u[k]), k
    assert controller.dof == 4 and controller.samples == exp.samples
    assert controller.period_s == exp.dt


def test_learning_from_a_log_is_the_learners():
    exp, result = simulated(trials=3)
    learner_v = result.trials[2].v  # learned from trials 1 and 2
    ff = None
    for n, trial in enumerate(result.trials[:2], start=1):
        log = {"t": trial.t, "q": trial.q, "qdot": trial.qdot}
        learned = exp.learn(log, ff, trial=n)
        assert learned.metrics["trial"] == n
        np.testing.assert_array_equal(learned.trial.q, trial.q)
        ff = learned.feedforward
    assert np.array_equal(ff, learner_v)


def test_learning_from_files(cli, tmp_path):
    cli("run", "rate-1000", "--quiet", "--trials", 2, "--out", tmp_path / "sim")
    exp = taskilc.Experiment.preset("rate-1000")
    learned = exp.learn(tmp_path / "sim" / "trial-01.csv")
    path = learned.write(tmp_path / "ff-02.csv")
    cli("learn", "rate-1000", "--log", tmp_path / "sim" / "trial-01.csv", "--out", tmp_path / "cli-02.csv")
    assert path.read_bytes() == (tmp_path / "cli-02.csv").read_bytes()
    # the controller takes the file
    controller = exp.controller(feedforward=path)
    again = exp.controller(feedforward=learned.feedforward)
    q, z = exp.robot.q0, np.zeros(4)
    assert np.array_equal(controller.torque(0.3, q, z), again.torque(0.3, q, z))


def test_force_learning_from_a_log():
    exp = taskilc.Experiment.preset("handwriting-circle")
    result = exp.run(trials=2)
    first = result.trials[0]
    learned = exp.learn({"t": first.t, "q": first.q, "qdot": first.qdot, "lambda_n": first.lambda_n})
    np.testing.assert_allclose(
        learned.force_correction_n, result.trials[1].force_correction_n, rtol=0, atol=1e-12
    )
    with pytest.raises(taskilc.ExperimentError, match="log.lambda_n: missing"):
        exp.learn({"t": first.t, "q": first.q, "qdot": first.qdot})


def test_refusals():
    exp = taskilc.Experiment.preset("lissajous")
    controller = exp.controller()
    q, z = exp.robot.q0, np.zeros(4)
    with pytest.raises(taskilc.ControlError, match=r"q\[2\] = NaN is not finite") as caught:
        controller.torque(0.0, [q[0], np.nan, q[2], q[3]], z)
    assert caught.value.code == 2
    with pytest.raises(taskilc.ControlError, match="before the trial's start"):
        controller.torque(-0.1, q, z)
    with pytest.raises(taskilc.ControlError, match="q has 3 entries, the robot has 4 joints") as caught:
        controller.torque(0.0, q[:3], z)
    assert caught.value.code == 1
    controller.set_limits(tracking_error_m=1e-3)
    off = q + np.array([0.1, 0, 0, 0])
    with pytest.raises(taskilc.ControlError, match="stopped at t = 0.2000 s") as caught:
        controller.torque(0.2, off, z)
    assert caught.value.code == 4 and controller.stopped
    controller.reset()
    assert not controller.stopped
    controller.torque(0.0, q, z)
    with pytest.raises(taskilc.ExperimentError, match="limits.tracking_error_m = -1: must be positive"):
        controller.set_limits(tracking_error_m=-1.0)
    with pytest.raises(taskilc.ExperimentError, match=r"feedforward = an array of shape \[3, 2\]"):
        controller.set_feedforward(np.zeros((3, 2)))
    t = np.arange(exp.samples) * exp.dt
    bad = {"t": t + 1e-4, "q": np.zeros((exp.samples, 4)), "qdot": np.zeros((exp.samples, 4))}
    with pytest.raises(taskilc.ExperimentError, match=r"log.t\[1\] = 0.0001: does not match the experiment's grid"):
        exp.learn(bad)
    with pytest.raises(taskilc.ExperimentError, match="log.qdot: missing"):
        exp.learn({"t": t, "q": np.zeros((exp.samples, 4))})
    with pytest.raises(taskilc.ExperimentError, match="cannot read the trial log: no such file"):
        exp.learn("/nonexistent/log.csv")
