"""A simulated robot that speaks ros2_control's interfaces: MuJoCo integrates an MJCF arm, the node
publishes `sensor_msgs/JointState` on `/joint_states` at its rate and applies the latest effort
command from `/effort_controller/commands` (`std_msgs/Float64MultiArray`) with a zero-order hold.

Each update is mujoco_ros2_control's cycle with a joint_state_broadcaster and an effort
forward_command_controller: read the state and publish it (stamped now; the efforts applied in
the `effort` field), take the latest command received (a message of the wrong length or not
finite is refused and the previous one kept), apply it as joint forces for one period (MuJoCo's
own steps, the model's timestep). A controller that answers each state before the next update
so acts one update after the reading it computed from.

Services: `~/reset` (std_srvs/Trigger) puts the arm at rest at q(0) with zero effort and returns,
as JSON, the timing since the last reset (updates, commands received, updates without a new
command, commands overwritten before being applied, state to command latency). The parameter
`fault` injects a fault at run time, for tests and demos: "none", "nan" or "nan:JOINT" (a NaN
position), "drop:JOINT" (the joint left out of the message), "freeze" (no updates, no messages), "stamp:hold" / "stamp:zero" / "stamp:slow" (the stamps stop advancing / are 0 /
advance a hundredth of a period an update),
"unsubscribe" (the command subscription removed; "none" makes it again).

    taskilc-ros-sim --ros-args -p experiment:=lissajous-250hz
    python -m taskilc_ros.sim --ros-args -p model:=examples/mujoco/planar_arm.xml -p experiment:=rate-1000
"""

from __future__ import annotations

import json
from collections import deque
import math
import sys
import time
from pathlib import Path
from typing import Any, List, Optional

import numpy as np
import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from . import params as P
from .controller import percentiles
from .plant import Plant
from .session import Refused, experiment_value, load_experiment

KEEP = 100_000  # timing samples kept between two resets
MAX_CATCH_UP = 25  # updates a late timer is caught up by, at most (0.1 s at 250 Hz)


def model_of(exp) -> Optional[Path]:
    """An experiment's MJCF file, when its robot is one."""
    if experiment_value(exp, "robot.kind") != "mjcf":
        return None
    file = Path(experiment_value(exp, "robot.file"))
    source = Path(exp.source)
    return file if file.is_absolute() or not source.is_file() else source.parent / file


class SimNode(Node):
    def __init__(self, **kwargs: Any):
        super().__init__("taskilc_sim", **kwargs)
        d = lambda name, default, text, ro=True: P.declare(self, name, default, text, read_only=ro)  # noqa: E731
        d("model", "", "MJCF file to integrate (default: the experiment's robot file, when it is MJCF)")
        d("experiment", "", "experiment (file or name) whose q(0) and control rate the robot takes")
        d("set", None, "overrides PATH=VALUE of the experiment, as taskilc --set")
        d("q0", None, "initial joint angles (rad), in joint_names order (default: the experiment's)")
        d("rate_hz", 0.0, "update rate (Hz): states published and commands applied (0: the experiment's control.rate_hz, else 250)")
        d("joint_names", None, "the model's joints to drive, in the command's order (default: the file's order)")
        d("joint_states_topic", "/joint_states", "where the states go")
        d("command_topic", "/effort_controller/commands", "the efforts to apply (Float64MultiArray, joint_names order)")
        d("realtime_priority", 0, "above 0: run SCHED_FIFO at this priority (1-99; needs the right to)")
        d("fault", "none", "a fault to inject: none, nan, nan:JOINT, drop:JOINT, freeze, unsubscribe, stamp:hold, stamp:zero, stamp:slow", False)

        exp = None
        spec = P.as_str("experiment", P.value(self, "experiment"))
        if spec:
            exp = load_experiment(spec, P.as_str_list("set", P.value(self, "set")))
        model = P.as_str("model", P.value(self, "model"))
        if not model:
            found = model_of(exp) if exp is not None else None
            if found is None:
                raise Refused("model is not set: -p model:=ARM.xml (an MJCF file), or an experiment whose robot is an MJCF file")
            model = str(found)
        rate = P.as_float("rate_hz", P.value(self, "rate_hz"), positive=True)
        if not rate:
            rate = float(experiment_value(exp, "control.rate_hz") or (1.0 / exp.dt)) if exp is not None else 250.0
        names = P.as_str_list("joint_names", P.value(self, "joint_names")) or None
        if names is None and exp is not None:
            robot_names = list(exp.robot.joint_names)
            names = robot_names if sorted(robot_names) == sorted(Plant(model, rate).file_joint_names) else None
        self.plant = Plant(model, rate, names)
        self.names = self.plant.joint_names
        q0 = P.as_float_list("q0", P.value(self, "q0"))
        if not q0:
            q0 = list(exp.robot.q0) if exp is not None else [0.0] * self.plant.dof
        if len(q0) != self.plant.dof:
            raise Refused(f"q0 has {len(q0)} angles, the model's joints are {', '.join(self.names)}")
        self.q0 = np.array(q0, dtype=float)
        self.plant.reset(self.q0)
        self.period = 1.0 / rate
        self.priority = P.as_int("realtime_priority", P.value(self, "realtime_priority"))
        self.command = np.zeros(self.plant.dof)
        self.fault = "none"
        self._set_fault(P.as_str("fault", P.value(self, "fault")))
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.command_topic = P.as_str("command_topic", P.value(self, "command_topic"))
        self.pub = self.create_publisher(JointState, P.as_str("joint_states_topic", P.value(self, "joint_states_topic")), self.qos)
        self.sub = None
        if self.fault != "unsubscribe":
            self._subscribe()
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.timer = self.create_timer(self.period, self._on_update, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.msg = JointState()
        self.grid0: Optional[int] = None  # the timer's instant of update 0 (monotonic ns)
        self.period_ns = int(round(self.period * 1e9))
        self.stamp0 = 0.0
        self.held_stamp: Optional[float] = None  # the stamp the fault stamp:hold repeats
        self.j = 0
        self._reset_stats()
        self.get_logger().info(
            f"simulating {self.plant.model_path} ({', '.join(self.names)}) at {rate:g} Hz, "
            f"{self.plant.substeps} MuJoCo steps of {self.plant.model.opt.timestep:g} s an update; q(0) = {np.round(self.q0, 6).tolist()}"
        )

    # ---- faults ----

    def _set_fault(self, fault: str) -> None:
        kind, _, joint = fault.partition(":")
        choices = "none, nan, nan:JOINT, drop:JOINT, freeze, unsubscribe, stamp:hold, stamp:zero or stamp:slow"
        if kind not in ("none", "nan", "drop", "freeze", "unsubscribe", "stamp") or (kind == "drop" and not joint):
            raise P.ParameterError(f"fault = {fault!r}: {choices}")
        if kind == "stamp":
            if joint not in ("hold", "zero", "slow"):
                raise P.ParameterError(f"fault = {fault!r}: {choices}")
        elif joint and joint not in self.names:
            raise P.ParameterError(f"fault = {fault!r}: {joint} is not one of {', '.join(self.names)}")
        self.fault = fault

    def _on_set_parameters(self, changed) -> SetParametersResult:
        for p in changed:
            if p.name != "fault":
                continue
            before = self.fault
            try:
                self._set_fault(P.as_str("fault", p.value))
            except P.ParameterError as e:
                return SetParametersResult(successful=False, reason=str(e))
            if self.fault == "unsubscribe" and self.sub is not None:
                self.destroy_subscription(self.sub)
                self.sub = None
            elif self.fault != "unsubscribe" and self.sub is None:
                self._subscribe()
            self.get_logger().warning(f"fault: {before} -> {self.fault}")
        return SetParametersResult(successful=True)

    def _subscribe(self) -> None:
        self.sub = self.create_subscription(Float64MultiArray, self.command_topic, self._on_command, self.qos)

    # ---- the robot ----

    def _on_command(self, msg: Float64MultiArray, info) -> None:
        arrived = P.received_ns(info) or time.time_ns()
        u = np.asarray(msg.data, dtype=float)
        st = self.stats
        if u.shape != (self.plant.dof,) or not np.all(np.isfinite(u)):
            st["refused"] += 1
            self.get_logger().error(
                f"command refused: {u.size} values {u.tolist()[:8]}, the joints are {', '.join(self.names)} (all finite)",
                throttle_duration_sec=1.0,
            )
            return
        st["received"] += 1
        moving = bool(np.any(u != 0.0))
        if moving and self.new_commands == 0 and self.published_at is not None:
            st["latency"].append((arrived - self.published_at) * 1e-9)
        self.new_commands += 1
        self.moving_commands += moving
        self.command = u

    def _on_update(self) -> None:
        """The updates due by now on the timer's grid: one, or with those a late timer skipped
        (the robot's time does not stop when the process is slow); a process stopped for longer
        than MAX_CATCH_UP updates is not caught up."""
        if self.fault == "freeze":
            self.grid0 = None
            return
        # the commands that arrived before now, as ros2_control's command subscription (its own
        # thread) would have delivered them, even when the executor picked this timer first
        P.drain(self.sub, self._on_command)
        now_ns = time.monotonic_ns()
        until = self.timer.time_until_next_call()
        scheduled = now_ns + (until if until is not None else 0) - self.period_ns  # this call's instant on the grid
        if self.grid0 is None:
            self.grid0 = scheduled
            self.stamp0 = time.time() - (now_ns - scheduled) * 1e-9
            self.j = -1
        due = int(round((scheduled - self.grid0) / self.period_ns))
        self.stats["lateness"].append((now_ns - scheduled) * 1e-9)
        if due - self.j > MAX_CATCH_UP:
            behind = due - self.j - 1
            self.get_logger().warning(f"{behind * self.period:.3f} s behind (the process was stopped?): the robot resumes from where it was")
            self.grid0 += behind * self.period_ns
            self.stamp0 += behind * self.period
            due -= behind
            self.stats["resumed"] += 1
        while self.j < due:
            self.j += 1
            self._update(self.stamp0 + self.j * self.period)
            if self.j < due:
                self.stats["caught_up"] += 1

    def _update(self, stamp: float) -> None:
        st = self.stats
        st["updates"] += 1
        # the timing of a controller's commands while it moves the arm (its idle zeros aside):
        # each update should bring exactly one new command
        if self.new_commands == 0 and np.any(self.command != 0.0):
            st["held_again"] += 1
        elif self.new_commands > 1 and self.moving_commands > 0:
            st["overwritten"] += self.new_commands - 1
        self.new_commands = 0
        self.moving_commands = 0
        # read and publish (joint_state_broadcaster), then write the held command and integrate
        q, qdot = self.plant.q, self.plant.qdot
        names = list(self.names)
        kind, _, joint = self.fault.partition(":")
        if kind == "nan":
            q[names.index(joint) if joint else len(names) - 1] = math.nan
        effort = self.command.copy()
        if kind == "drop":
            keep = [i for i, x in enumerate(names) if x != joint]
            names, q, qdot, effort = [names[i] for i in keep], q[keep], qdot[keep], effort[keep]
        if kind == "stamp":
            if self.held_stamp is None:
                self.held_stamp = stamp
            elif joint == "slow":
                self.held_stamp += 0.01 * self.period
            stamp = 0.0 if joint == "zero" else self.held_stamp
        else:
            self.held_stamp = None
        m = self.msg
        sec = math.floor(stamp)
        m.header.stamp.sec = int(sec)
        m.header.stamp.nanosec = min(int(round((stamp - sec) * 1e9)), 999_999_999)
        m.name = names
        m.position = q.tolist()
        m.velocity = qdot.tolist()
        m.effort = effort.tolist()
        self.published_at = time.time_ns()
        self.pub.publish(m)
        self.plant.update(self.command)

    def _on_reset(self, request, response):
        self.plant.reset(self.q0)
        self.command = np.zeros(self.plant.dof)
        st = self.stats
        report = {
            "updates": st["updates"],
            "commands_received": st["received"],
            "commands_refused": st["refused"],
            # while the commands are not all zero (a trial running):
            "updates_without_a_new_command": st["held_again"],
            "commands_overwritten": st["overwritten"],
            "state_to_command": percentiles(st["latency"]),  # a state's publication to the next command's arrival
            "updates_caught_up": st["caught_up"],
            "timer_lateness": percentiles(st["lateness"]),  # run late, after the one before, by a late timer
            "resumed_after_a_stop": st["resumed"],
            "subscribers": self.pub.get_subscription_count(),
        }
        self._reset_stats()
        response.success = True
        response.message = json.dumps(report)
        return response

    def _reset_stats(self) -> None:
        self.stats = {"updates": 0, "received": 0, "refused": 0, "held_again": 0, "overwritten": 0, "latency": deque(maxlen=KEEP), "caught_up": 0, "resumed": 0, "lateness": deque(maxlen=KEEP)}
        self.new_commands = 0
        self.moving_commands = 0
        self.published_at: Optional[int] = None  # system time (ns) of the last state's publication


def main(args: Optional[List[str]] = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    P.interrupt_on_signals()
    try:
        node = SimNode()
    except (Refused, P.ParameterError, ValueError, RuntimeError) as e:
        print(f"taskilc_sim: {e}", file=sys.stderr, flush=True)
        rclpy.try_shutdown()
        raise SystemExit(2)
    P.settle_process(node, node.priority)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
