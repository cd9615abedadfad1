"""The nodes' trial logic without ROS: the in-process runs (TrialSession ticked from a MuJoCo
Plant) against taskilc's own simulation, the safety stops, the files, the names. These need
taskilc and MuJoCo, not the ROS wheels."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import MUJOCO_MISSING, REPO, ROS

import taskilc
from taskilc_ros.session import Limits, Refused, TrialSession, default_limits, load_experiment, parse_overrides

EXPERIMENT = ROS / "taskilc_ros" / "experiments" / "lissajous-250hz.toml"
MODEL = ROS / "taskilc_ros" / "experiments" / "planar_arm_geared.xml"
PAPER_ARM = REPO / "examples" / "mujoco" / "planar_arm.xml"

needs_mujoco = pytest.mark.skipif(bool(MUJOCO_MISSING), reason=MUJOCO_MISSING)


@needs_mujoco
def test_in_process_without_delay_is_taskilcs_simulation(tmp_path):
    """MuJoCo integrating the geared arm, the torque held over each 4 ms tick, is taskilc's own
    sampled-data simulation of the experiment: the plant file and the experiment are one arm."""
    from taskilc_ros.inprocess import run_in_process

    exp = load_experiment(str(EXPERIMENT))
    session = run_in_process(exp, MODEL, tmp_path, trials=3, delay_updates=0, log=lambda *a: None)
    ref = [m["rms_error_m"] for m in exp.run(trials=3, records="none").metrics]
    np.testing.assert_allclose(session.history, ref, rtol=1e-12, atol=0)


@needs_mujoco
def test_a_grid_finer_than_the_controller(tmp_path):
    """rate-slow-gains: a 100 Hz controller on a 1 ms grid, ten log rows per tick holding the
    reading; the states at the ticks and the learned feedforward are the simulator's."""
    from taskilc_ros.inprocess import run_in_process

    exp = load_experiment("rate-slow-gains", ["simulation.substeps=4"])  # RK4 at MuJoCo's 0.25 ms
    session = run_in_process(exp, PAPER_ARM, tmp_path, trials=2, delay_updates=0, log=lambda *a: None)
    assert session.per_tick == 10
    ref = exp.run(trials=3)
    for n in (1, 2):
        log = np.loadtxt(tmp_path / f"trial-{n:02d}.csv", delimiter=",", skiprows=1)
        np.testing.assert_allclose(log[::10, 1:5], ref.trials[n - 1].q[::10], rtol=0, atol=1e-12)
    ff = np.loadtxt(tmp_path / "feedforward-03.csv", delimiter=",", skiprows=1)[:, 1:3]
    np.testing.assert_allclose(ff, ref.trials[2].v, rtol=0, atol=1e-12)


def session_at_rest(tmp_path, **limits):
    exp = load_experiment(str(EXPERIMENT))
    lim = default_limits(exp)
    for k, v in limits.items():
        setattr(lim, k, v)
    logged = []
    s = TrialSession(exp, tmp_path, trials=3, limits=lim, log=lambda level, text: logged.append((level, text)))
    return s, exp.robot.q0.copy(), np.zeros(4), logged


def test_stops_send_zero_and_the_trial_is_repeated(tmp_path):
    s, q0, z, logged = session_at_rest(tmp_path)
    assert s.start() == 1
    assert s.tick(0, q0, z).any()
    bad = q0.copy()
    bad[1] = np.nan
    u = s.tick(1, bad, z)
    assert not s.active and not u.any()
    assert s.outcomes[-1].status == "stopped" and "not finite: q2 = nan" in s.outcomes[-1].reason
    assert logged[-1][0] == "error" and "trial 1 (attempt 1) stopped at t = 0.004 s (tick 1)" in logged[-1][1]
    assert (tmp_path / "trial-01-stopped-1.csv").exists()
    assert not s.tick(2, q0, z).any()  # after a stop: zeros, nothing computed
    # the same trial again, with the same (zero) feedforward
    assert s.start() == 1 and s.attempt == 2
    summary = json.loads((tmp_path / "trials.json").read_text())
    assert summary["outcomes"][0]["status"] == "stopped"
    with pytest.raises(Refused, match="trial 1 is running"):
        s.start()


@pytest.mark.parametrize(
    "limits, reading, expect",
    [
        ({}, lambda q, z: (q + [0.1, 0, 0, 0], z), "the robot is not at q(0): q1 is 0.1 rad from it"),
        ({}, lambda q, z: (q, z + [0, 0, 0.2, 0]), "the robot is not at rest: qdot3 = 0.2 rad/s"),
        ({"max_joint_speed_radps": 0.01, "start_speed_radps": None}, lambda q, z: (q, z + [0, 0.02, 0, 0]), "joint speed qdot2 = 0.02 rad/s beyond max_joint_speed_radps = 0.01"),
        ({"torque_nm": np.array([1e-9])}, lambda q, z: (q, z), "torque u1 = 1.212e-07 N m beyond torque_limit_nm = 1e-09"),
        ({"tracking_error_m": 1e-3, "start_tolerance_rad": None}, lambda q, z: (q + [0.1, 0, 0, 0], z), "the task error"),
    ],
)
def test_safety_checks_at_tick_0(tmp_path, limits, reading, expect):
    s, q0, z, _ = session_at_rest(tmp_path, **limits)
    s.start()
    q, qdot = reading(q0, z)
    assert not s.tick(0, q, qdot).any()
    assert not s.active and expect in s.outcomes[-1].reason, s.outcomes[-1].reason


def test_a_whole_trial_and_missed_ticks(tmp_path):
    """A trial held at rest at q(0): every tick run but a few missed, whose rows hold the reading
    before; the log and the feedforward are the files `taskilc learn` reads and writes."""
    s, q0, z, logged = session_at_rest(tmp_path, tracking_error_m=None)  # x_d moves away from the arm at rest
    s.start()
    for k in range(s.ticks):
        if k in (10, 11, 500):
            continue
        s.tick(k, q0, z)
    assert not s.active
    s.finish()
    out = s.outcomes[-1]
    assert out.status == "learned" and out.timing["skipped_ticks"] == 3 and out.files["feedforward_out"] == "feedforward-02.csv"
    log = np.loadtxt(tmp_path / "trial-01.csv", delimiter=",", skiprows=1)
    assert log.shape == (751, 13) and np.allclose(log[:, 0], np.arange(751) * 0.004)
    np.testing.assert_array_equal(log[11, 9:], log[9, 9:])  # the torque the robot held
    again = load_experiment(str(EXPERIMENT)).learn(tmp_path / "trial-01.csv")
    np.testing.assert_array_equal(again.feedforward, np.loadtxt(tmp_path / "feedforward-02.csv", delimiter=",", skiprows=1)[:, 1:3])
    assert "trial 1: rms error" in logged[-1][1]


def test_names_and_overrides(tmp_path):
    assert parse_overrides(["learning.phi=6", 'learning.law="PI"', "control.rate_hz=125.0", "x=[1, 2]", "on=true", "law=PI"]) == {
        "learning.phi": 6,
        "learning.law": "PI",
        "control.rate_hz": 125.0,
        "x": [1, 2],
        "on": True,
        "law": "PI",
    }
    with pytest.raises(Refused, match="expected PATH=VALUE"):
        parse_overrides(["phi"])
    assert load_experiment("lissajous-250hz").name == "lissajous-250hz"  # the package's own
    assert load_experiment("lissajous").name == "lissajous"  # taskilc's built-in
    with pytest.raises(Refused, match="not a built-in experiment"):
        load_experiment("no-such-experiment")
    with pytest.raises(taskilc.ExperimentError):
        load_experiment("lissajous", ["simulation.dt_s=0"])
    with pytest.raises(Refused, match="torque_limit_nm"):
        TrialSession(load_experiment("lissajous"), tmp_path, limits=Limits(torque_nm=np.array([1.0, 2.0])))


def test_joint_names_in_another_order(tmp_path):
    """A URDF/MJCF robot's joint_names in another order than its file's: the readings are taken
    in the file's order, and the command array goes out in joint_names' order (the default of
    command_joint_names), not in the file's."""
    from taskilc_ros.session import resolve_joint_names

    robot = ["q1", "q2", "q3", "q4"]
    names, cmd, order = resolve_joint_names("mjcf", robot, ["q3", "q1", "q4", "q2"], [])
    assert names == robot and cmd == ["q3", "q1", "q4", "q2"]
    u = np.array([1.0, 2.0, 3.0, 4.0])  # u1..u4, the robot's order
    assert u[order].tolist() == [3.0, 1.0, 4.0, 2.0]
    # given explicitly, command_joint_names wins
    _, cmd, order = resolve_joint_names("mjcf", robot, ["q3", "q1", "q4", "q2"], ["q4", "q3", "q2", "q1"])
    assert cmd == ["q4", "q3", "q2", "q1"] and u[order].tolist() == [4.0, 3.0, 2.0, 1.0]
    # a planar robot's names are labels of q1..qn in order
    names, cmd, order = resolve_joint_names("planar", robot, ["a", "b", "c", "d"], [])
    assert names == cmd == ["a", "b", "c", "d"] and order.tolist() == [0, 1, 2, 3]
    with pytest.raises(Refused, match="not joints of the robot's MJCF file"):
        resolve_joint_names("mjcf", robot, ["q1", "q2", "q3", "elbow"], [])
    with pytest.raises(Refused, match="one distinct name each"):
        resolve_joint_names("mjcf", robot, ["q1", "q1", "q3", "q4"], [])
    with pytest.raises(Refused, match="command_joint_names"):
        resolve_joint_names("mjcf", robot, [], ["q1", "q2", "q3"])


def test_the_torque_limit_defaults_to_the_experiments(tmp_path):
    exp = load_experiment(str(EXPERIMENT))
    assert default_limits(exp).torque_nm is None  # none in the experiment: no torque check
    one = load_experiment(str(EXPERIMENT), ["plant.torque_limit_nm=5.0"])
    np.testing.assert_array_equal(default_limits(one).torque_nm, [5.0] * 4)
    each = load_experiment(str(EXPERIMENT), ["plant.torque_limit_nm=[4.0, 3.0, 2.0, 1.0]"])
    np.testing.assert_array_equal(default_limits(each).torque_nm, [4.0, 3.0, 2.0, 1.0])
    s = TrialSession(each, tmp_path, trials=1, limits=default_limits(each), log=lambda *a: None)
    np.testing.assert_array_equal(s.limits.torque_nm, [4.0, 3.0, 2.0, 1.0])
