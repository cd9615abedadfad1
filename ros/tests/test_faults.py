"""Faults over real DDS, the controller node and the simulated robot in two processes: the robot
stopped mid-trial (stale states), a NaN joint state, a joint missing from the message, the
command topic unsubscribed, a tracking error and a torque beyond their limits. Each stops the
trial with a clear log line, the robot gets zero torque, and the node runs the next trial. A
start is refused while the states cannot be used; the node shut down mid-trial sends zero. And a
joint name the robot does not have is refused at the node's start, with the robot's names."""

from __future__ import annotations

import signal
import subprocess
import sys
import time


from conftest import PRIORITY, ROS

EXPERIMENT = ROS / "taskilc_ros" / "experiments" / "lissajous-250hz.toml"
# short trials: the figure in 0.6 s and 1.4 s of hold (500 ticks at 250 Hz): a fault injected
# 0.2 s in, even a second late (a loaded machine's service call), lands inside the trial
SHORT = ["motion.duration_s=0.6", "motion.hold_s=1.4"]


def zero_efforts(ros, topic="/joint_states", count=3, timeout=3.0) -> float:
    """Seconds until the robot reports `count` joint states in a row with zero efforts (the
    command it applies); fails after `timeout`."""
    from sensor_msgs.msg import JointState

    run = [0]
    sub = ros.node.create_subscription(
        JointState, topic, lambda m: run.__setitem__(0, run[0] + 1 if all(e == 0.0 for e in m.effort) else 0), 10
    )
    try:
        start = time.monotonic()
        while run[0] < count:
            assert time.monotonic() - start < timeout, f"the robot's efforts on {topic} are not zero {timeout} s after the stop"
            ros.executor.spin_once(timeout_sec=0.02)
        return time.monotonic() - start
    finally:
        ros.node.destroy_subscription(sub)


def wait(op, seconds):
    end = time.monotonic() + seconds
    op.spin_until(lambda: time.monotonic() > end, seconds + 1, "a pause")


def test_faults_stop_the_trial_and_the_node_runs_the_next(ros, tmp_path):
    sim = ros.launch("taskilc_sim", "taskilc_ros.sim", "-p", f"experiment:={EXPERIMENT}", "-p", f"realtime_priority:={PRIORITY}")
    ctl = ros.launch(
        "taskilc_controller",
        "taskilc_ros.controller",
        "-p", f"experiment:={EXPERIMENT}",
        "-p", f"set:={SHORT!r}".replace("'", '"'),
        "-p", f"out:={tmp_path / 'run'}",
        "-p", "trials:=20",
        "-p", "tracking_error_limit_m:=0.5",  # the short trials' first errors pass 0.1 m
        "-p", f"realtime_priority:={PRIORITY}",
    )  # fmt: skip
    op = ros.operator()
    op.wait_ready(timeout=60)
    # the parameter clients created and discovered once, before the trials
    ros.parameter_client("/taskilc_sim")
    ros.parameter_client("/taskilc_controller")
    trial = op.run_trial(timeout=20)
    assert trial["status"] == "learned", trial
    n = 1

    def fault_case(inject, undo, expect, name):
        nonlocal n
        n += 1
        result = op.run_trial(timeout=20, during=lambda: (wait(op, 0.2), inject()))
        assert result["status"] == "stopped", (name, result)
        assert result["trial"] == n, (name, result)
        assert expect in result["reason"], (name, result["reason"])
        undo()
        zero_efforts(ros)
        # as an operator would: the robot's states flowing again (a resumed process catches up
        # on its timer first, which on a loaded machine takes some ticks) before the rerun
        wait(op, 0.5)
        log = ctl.text()
        assert f"trial {n} (attempt 1) stopped at t = " in log and expect in log and "zero torque sent" in log, log[-2000:]
        again = op.run_trial(timeout=20)
        assert again["status"] == "learned" and again["trial"] == n and again["attempt"] == 2, (name, again)
        return result

    # the robot's process stopped mid-trial: no state for longer than the timeout (5 ticks)
    r = fault_case(sim.pause, sim.resume, "joint state stale", "stale")
    assert 0.15 < r["t"] < 1.5, r
    # a NaN position
    fault_case(
        lambda: ros.set_parameter("/taskilc_sim", "fault", "nan:q2"),
        lambda: ros.set_parameter("/taskilc_sim", "fault", "none"),
        "a reading that is not finite: q2 position nan",
        "NaN",
    )
    # a joint left out of the message
    fault_case(
        lambda: ros.set_parameter("/taskilc_sim", "fault", "drop:q3"),
        lambda: ros.set_parameter("/taskilc_sim", "fault", "none"),
        "joint q3 missing from /joint_states (it names q1, q2, q4",
        "missing joint",
    )
    # nobody listening to the commands: what the node can see is the topic's subscriber count
    fault_case(
        lambda: ros.set_parameter("/taskilc_sim", "fault", "unsubscribe"),
        lambda: ros.set_parameter("/taskilc_sim", "fault", "none"),
        "no subscriber on /effort_controller/commands",
        "unsubscribed",
    )
    # stamps that stop advancing, or advance too little to reach the next tick: the trial stops
    # (the robot would otherwise hold the last torque while the states look fresh)
    fault_case(
        lambda: ros.set_parameter("/taskilc_sim", "fault", "stamp:hold"),
        lambda: ros.set_parameter("/taskilc_sim", "fault", "none"),
        "does not advance past the one before",
        "repeated stamps",
    )
    fault_case(
        lambda: ros.set_parameter("/taskilc_sim", "fault", "stamp:slow"),
        lambda: ros.set_parameter("/taskilc_sim", "fault", "none"),
        "no tick run for",
        "slow stamps",
    )
    # unstamped states (0) at the start: the start succeeds, tick 0 is refused
    n += 1
    ros.set_parameter("/taskilc_sim", "fault", "stamp:zero")
    result = op.run_trial(timeout=20)
    assert result["status"] == "stopped" and result["trial"] == n and "stamped 0" in result["reason"], result
    ros.set_parameter("/taskilc_sim", "fault", "none")
    zero_efforts(ros)
    again = op.run_trial(timeout=20)
    assert again["status"] == "learned" and again["trial"] == n, again
    # the limits, set between trials as ROS parameters
    ros.set_parameter("/taskilc_controller", "tracking_error_limit_m", 1e-4)
    fault_case(lambda: None, lambda: ros.set_parameter("/taskilc_controller", "tracking_error_limit_m", 0.5), "exceeded the limit 1.0000e-4 m", "tracking error")
    ros.set_parameter("/taskilc_controller", "torque_limit_nm", [0.2])
    fault_case(lambda: None, lambda: ros.set_parameter("/taskilc_controller", "torque_limit_nm", [100.0]), "beyond torque_limit_nm = 0.2", "torque")

    # a start is refused while the joint states cannot be used, naming what is wrong
    ros.set_parameter("/taskilc_sim", "fault", "drop:q3")
    wait(op, 0.1)
    refused = op.call(op.start_client)
    assert not refused.success and "joint q3 missing" in refused.message, refused.message
    ros.set_parameter("/taskilc_sim", "fault", "none")
    wait(op, 0.1)
    assert ctl.alive() and sim.alive()
    status = op.status()
    assert status["completed"] == n and not status["active"], status

    # the node shut down mid-trial (Ctrl-C) sends zero torque before it exits
    op.reset()
    wait(op, 0.05)
    op.start()
    wait(op, 0.2)
    ctl.expected_exit = True
    ctl.popen.send_signal(signal.SIGINT)
    ctl.popen.wait(timeout=10)
    zero_efforts(ros)
    assert "stopped at t = " in ctl.text() and "the node was shut down; zero torque sent" in ctl.text()


def test_unknown_joint_name_refused_at_start(ros, tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "taskilc_ros.controller", "--ros-args", "-p", f"experiment:={EXPERIMENT}", "-p", "joint_names:=[q1, q2, q3, elbow]"],
        env=ros.env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2, done.stdout + done.stderr
    assert "joint_names: elbow not joints of the robot's MJCF file; its joints are q1, q2, q3, q4" in done.stderr, done.stderr


def test_a_joint_named_twice_is_refused(ros, tmp_path):
    """A JointState naming a joint twice: which reading is which is unknown, the message is
    refused with a clear line (no DDS traffic needed: the node's reading of one message)."""
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState

    from taskilc_ros.controller import ControllerNode

    node = ControllerNode(
        context=ros.context,
        parameter_overrides=[Parameter("experiment", value=str(EXPERIMENT)), Parameter("out", value=str(tmp_path / "run"))],
    )
    try:
        m = JointState(name=["q1", "q2", "q2", "q4"], position=[0.0] * 4, velocity=[0.0] * 4)
        fault = node._read(m, time.monotonic())
        assert "names q2 more than once" in fault, fault
        m = JointState(name=["q1", "q2", "q3", "q4"], position=[0.0] * 4, velocity=[0.0] * 4)
        assert node._read(m, time.monotonic()) == ""
    finally:
        node.destroy_node()
