"""taskilc's controller as a ROS 2 node, on the interfaces a ros2_control robot exposes.

It reads `sensor_msgs/JointState` (joint_state_broadcaster's `/joint_states`), picks the robot's
joints by name, computes eq. 2 (eq. 26 with contact) with `taskilc.Controller` at the
experiment's rate and publishes the efforts as `std_msgs/Float64MultiArray` (an effort
`forward_command_controller`'s `/<name>/commands`). Tick k (t = k periods into the trial) runs on
the joint state whose stamp reaches it (`tick:=joint_states`, the default: the command leaves
as soon as the state is in, the way a ros2_control controller's update() follows read()), or
with `tick:=timer` on a timer at the rate, holding the last reading, phase-locked at each trial's
start to fall between the states' arrivals. A trial starts on `~/start_trial`
(std_srvs/Trigger) and ends at the experiment's horizon or on `~/stop_trial`; its log is written
to the run folder in the format `taskilc learn` reads, the experiment's law learns the next
feedforward from it (`Experiment.learn`, the file `taskilc learn` writes), and the next trial runs
with it. `~/trial_result` (std_msgs/String, JSON) tells how each trial ended.

Safety: a joint state older than `state_timeout_s` (aged from the middleware's reception time),
a NaN reading, a joint missing from the message or named twice, with tick:=joint_states a stamp
of 0 at the start, a stamp not past the one before or no tick run for `state_timeout_s`, no
subscriber on the command topic, a joint speed beyond `max_joint_speed_radps`, a
torque beyond `torque_limit_nm` or a tracking error beyond `tracking_error_limit_m` sends zero
torque and ends the trial with the reason; no torque is ever computed from such a reading. The
trial is then repeated with the same feedforward on the next `~/start_trial`.

    taskilc-ros-controller --ros-args -p experiment:=lissajous-250hz -p out:=run1
    python -m taskilc_ros.controller --ros-args -p experiment:=my.toml -r __ns:=/arm
"""

from __future__ import annotations

import json
import math
import re
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import rclpy
import rclpy.duration
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

import taskilc

from . import params as P
from .session import Limits, Refused, TrialSession, default_limits, experiment_value, load_experiment, resolve_joint_names

PHASE_STATES = 5  # joint states whose arrivals give the timer's phase at a trial's start

DYNAMIC = (
    "state_timeout_s",
    "torque_limit_nm",
    "tracking_error_limit_m",
    "max_joint_speed_radps",
    "feedforward_limit_n",
    "start_tolerance_rad",
    "start_speed_radps",
)


def percentiles(values: List[float]) -> Dict[str, float]:
    if not values:
        return {}
    a = np.asarray(values) * 1e3
    return {"p50_ms": float(np.percentile(a, 50)), "p99_ms": float(np.percentile(a, 99)), "max_ms": float(a.max())}


class ControllerNode(Node):
    """See the module's documentation; every parameter has a description (`ros2 param
    describe`)."""

    def __init__(self, **kwargs: Any):
        super().__init__("taskilc_controller", **kwargs)
        d = lambda name, default, text, ro=True: P.declare(self, name, default, text, read_only=ro)  # noqa: E731
        d("experiment", "", "experiment file (TOML), built-in name, or one of taskilc_ros's (lissajous-250hz)")
        d("set", None, "overrides PATH=VALUE as taskilc --set takes them, e.g. ['learning.phi=6']")
        d("joint_names", None, "the JointState names of the robot's joints, in the robot's order (default: the robot's names)")
        d("command_joint_names", None, "the joints of the command array, in its order (the effort controller's joints; default joint_names)")
        d("joint_states_topic", "/joint_states", "sensor_msgs/JointState to read")
        d("command_topic", "/effort_controller/commands", "std_msgs/Float64MultiArray of efforts to publish")
        d("rate_hz", 0.0, "controller rate (Hz); 0: the experiment's control.rate_hz, else its grid's")
        d("tick", "joint_states", "'joint_states': tick on each joint state (its stamp gives the tick; faster states are decimated); 'timer': tick at rate_hz holding the last reading")
        d("timer_phase", 0.3, "timer mode: tick this fraction of a period after the joint states arrive (locked at each trial's start); negative: free-running")
        d("out", "", "run folder (default taskilc-ros/<experiment name>); refused if it holds a run")
        d("trials", 0, "trials to run (0: the experiment's learning.trials)")
        d("publish_when_idle", True, "send zero torque at the rate between trials")
        d("realtime_priority", 0, "above 0: run SCHED_FIFO at this priority (1-99; needs the right to)")
        d("state_timeout_s", 0.0, "a reading older than this stops the trial (0: 5 periods)", False)
        d("torque_limit_nm", None, "a computed |u_i| beyond this stops the trial: one value or one per joint (unset: the experiment's [plant] torque_limit_nm, if any; [0]: no check)", False)
        d("tracking_error_limit_m", 0.1, "|x - x_d| beyond this stops the trial (0: no check)", False)
        d("max_joint_speed_radps", -1.0, "|qdot_i| beyond this stops the trial (-1: the experiment's simulation.max_joint_speed_radps; 0: no check)", False)
        d("feedforward_limit_n", 0.0, "clamp each component of the feedforward v_n to +- this (0: none)", False)
        d("start_tolerance_rad", 0.05, "tick 0 needs |q - q(0)| within this (0: no check)", False)
        d("start_speed_radps", 0.05, "tick 0 needs |qdot| within this (0: no check)", False)

        spec = P.as_str("experiment", P.value(self, "experiment"))
        if not spec:
            raise Refused("experiment is not set: --ros-args -p experiment:=FILE_OR_NAME (e.g. lissajous-250hz)")
        overrides = P.as_str_list("set", P.value(self, "set"))
        exp = load_experiment(spec, overrides)
        rate = P.as_float("rate_hz", P.value(self, "rate_hz"), positive=True)
        own_rate = experiment_value(exp, "control.rate_hz")
        if rate and rate != (own_rate or 1.0 / exp.dt):
            exp = exp.with_params({"control.rate_hz": rate})
            overrides = [*overrides, f"control.rate_hz={rate!r}"]
        self.exp = exp
        self.overrides = overrides
        robot = exp.robot
        self.n = robot.dof
        kind = experiment_value(exp, "robot.kind")
        self.robot_names = list(robot.joint_names)
        self.joint_names, self.command_names, self.command_order = resolve_joint_names(
            kind,
            self.robot_names,
            P.as_str_list("joint_names", P.value(self, "joint_names")),
            P.as_str_list("command_joint_names", P.value(self, "command_joint_names")),
        )
        self.tick_mode = P.as_str("tick", P.value(self, "tick"))
        if self.tick_mode not in ("timer", "joint_states"):
            raise Refused(f"tick = {self.tick_mode!r}: 'timer' or 'joint_states'")
        self.phase = P.as_float("timer_phase", P.value(self, "timer_phase"))
        if self.phase is not None and self.phase >= 1:
            raise Refused(f"timer_phase = {self.phase}: a fraction of the period below 1 (negative: free-running)")
        out = P.as_str("out", P.value(self, "out")) or str(Path("taskilc-ros") / exp.name)
        out_path = Path(out)
        if (out_path / "trials.json").exists():
            raise Refused(f"out = {out}: holds a run already (trials.json); give another folder or remove it")
        trials = P.as_int("trials", P.value(self, "trials"))
        self.priority = P.as_int("realtime_priority", P.value(self, "realtime_priority"))
        self.publish_when_idle = P.as_bool("publish_when_idle", P.value(self, "publish_when_idle"))

        self.session = TrialSession(exp, out_path, trials or None, default_limits(exp), self._log)
        self.session.timing_hook = self._trial_timing
        self.period = self.session.period
        self.period_ns = int(round(self.period * 1e9))
        self.t0_ns = 0
        self._apply_dynamic({})
        self.add_on_set_parameters_callback(self._on_set_parameters)

        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.states_topic = P.as_str("joint_states_topic", P.value(self, "joint_states_topic"))
        self.command_topic = P.as_str("command_topic", P.value(self, "command_topic"))
        self.pub = self.create_publisher(Float64MultiArray, self.command_topic, qos)
        self.result_pub = self.create_publisher(String, "~/trial_result", QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
        self.sub = self.create_subscription(JointState, self.states_topic, self._on_state, qos)
        self.create_service(Trigger, "~/start_trial", self._on_start)
        self.create_service(Trigger, "~/stop_trial", self._on_stop)
        self.create_service(Trigger, "~/status", self._on_status)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.timer = self.create_timer(self.period, self._on_timer, clock=steady)  # ticks, or the watchdog
        self.phase_timer = self.create_timer(max(self.phase or 0.0, 0.01) * self.period, self._on_phase, clock=steady)
        self.phase_timer.cancel()

        # the reading held: q, qdot (robot order), arrival (monotonic s), stamp (s)
        self.held: Optional[tuple] = None
        self.state_fault = ""  # why the last message could not be used ("" when it could)
        self._names_seen: Optional[List[str]] = None
        self._index: Optional[np.ndarray] = None
        self._warned = ""
        self.t0: Optional[float] = None  # monotonic time of tick 0 (timer) or its stamp (joint_states)
        self.waiting_phase = False
        self.phase_arrivals: List[float] = []
        self.started_at = 0.0
        self.last_tick_at = 0.0  # monotonic time of the last tick run (the start's, before tick 0)
        self._trial_stamp: Optional[float] = None  # the last usable state's stamp in this trial
        self.totals = {"commands_published": 0, "states_received": 0, "states_refused": 0}
        self._reset_trial_stats()
        self.msg = Float64MultiArray()
        self.get_logger().info(
            f"experiment {exp.name} ({exp.source}{'; ' + ', '.join(overrides) if overrides else ''}): "
            f"{self.n} joints {', '.join(self.joint_names)} read from {self.states_topic}, efforts "
            f"[{', '.join(self.command_names)}] to {self.command_topic}, {1.0 / self.period:g} Hz ({self.tick_mode}), "
            f"{self.session.ticks} ticks ({(self.session.ticks - 1) * self.period:g} s) a trial, {self.session.trials} trials, "
            f"run folder {out_path}; waiting for ~/start_trial"
        )
        for w in exp.warnings:
            self.get_logger().warning(f"experiment: {w}")

    # ---- parameters ----

    def _limits_from(self, values: Dict[str, Any]) -> tuple:
        get = lambda name: values[name] if name in values else P.value(self, name)  # noqa: E731
        timeout = P.as_float("state_timeout_s", get("state_timeout_s"), positive=True) or 5 * self.period
        given = get("torque_limit_nm")
        torque = P.as_float_list("torque_limit_nm", given)
        if torque and all(t == 0 for t in torque):
            torque = []  # [0]: no torque check
        elif given is None:
            own = default_limits(self.exp).torque_nm  # unset: the experiment's [plant] torque_limit_nm
            torque = own.tolist() if own is not None else []
        track = P.as_float("tracking_error_limit_m", get("tracking_error_limit_m"), positive=True)
        speed = P.as_float("max_joint_speed_radps", get("max_joint_speed_radps"))
        if speed is not None and speed < 0:
            speed = default_limits(self.exp).max_joint_speed_radps
        ff = P.as_float("feedforward_limit_n", get("feedforward_limit_n"), positive=True)
        tol = P.as_float("start_tolerance_rad", get("start_tolerance_rad"), positive=True)
        tol_speed = P.as_float("start_speed_radps", get("start_speed_radps"), positive=True)
        limits = Limits(
            torque_nm=np.array(torque) if torque else None,
            tracking_error_m=track or None,
            max_joint_speed_radps=speed or None,
            feedforward_n=ff or None,
            start_tolerance_rad=tol or None,
            start_speed_radps=tol_speed or None,
        )
        return timeout, limits

    def _apply_dynamic(self, values: Dict[str, Any]) -> None:
        timeout, limits = self._limits_from(values)
        self.session.set_limits(limits)
        self.timeout = timeout

    def _on_set_parameters(self, changed) -> SetParametersResult:
        values = {p.name: p.value for p in changed if p.name in DYNAMIC}
        if not values:
            return SetParametersResult(successful=True)
        try:
            self._apply_dynamic(values)
        except (P.ParameterError, Refused) as e:
            return SetParametersResult(successful=False, reason=str(e))
        self.get_logger().info(f"limits for the next trial: {', '.join(f'{k} = {v}' for k, v in values.items())}")
        return SetParametersResult(successful=True)

    # ---- joint states ----

    def _arrival(self, info) -> float:
        """The monotonic time the middleware received the message (its MessageInfo's
        received_timestamp, on the system clock), not when this callback runs: after a stall the
        states queued meanwhile are as old as they are. The callback's time when not given (or
        when the clocks disagree the wrong way)."""
        now = time.monotonic()
        received = P.received_ns(info)
        if received:
            waited = (time.time_ns() - received) * 1e-9
            if waited > 0:
                return now - waited
        return now

    def _on_state(self, msg: JointState, info) -> None:
        if not self._take(msg, info):
            return
        # in joint_states mode a tick runs on the newest state only: the states already waiting
        # behind this one (queued during a stall) are read first, each checked, and only the last
        # drives a tick (the ticks of the others are missed, and counted)
        if self.tick_mode == "joint_states" and self.session.active:
            P.drain(self.sub, self._take)
            if self.session.active and not self.state_fault and self.held is not None:
                self._tick_on_state()

    def _take(self, msg: JointState, info) -> bool:
        """Reads one message into the reading held, with its checks; False when it was refused
        (the trial, if one runs, is then stopped)."""
        arrival = self._arrival(info)
        self.totals["states_received"] += 1
        prev = self.held[3] if self.held is not None else None
        fault = self._read(msg, arrival, P.received_ns(info))
        if not fault and self.session.active and self.tick_mode == "joint_states":
            stamp = self.held[3]
            if self.t0 is None and self._trial_stamp is None and stamp <= 0:
                fault = "a joint state stamped 0: tick:=joint_states needs the robot's stamps (use tick:=timer for unstamped states)"
            elif self._trial_stamp is not None and stamp <= self._trial_stamp:
                fault = (
                    f"the joint state's stamp {stamp:.9f} s does not advance past the one before ({self._trial_stamp:.9f} s): "
                    "repeated or backwards stamps cannot give the ticks"
                )
            if fault:
                self.held = (self.held[0], self.held[1], self.held[2], prev if prev is not None else stamp)
            else:
                self._trial_stamp = stamp
        if fault:
            self.totals["states_refused"] += 1
            self.state_fault = fault
            kind = re.sub(r"-?[0-9][0-9.e+-]*", "#", fault)  # once per kind of fault, not per message
            if kind != self._warned:
                self.get_logger().error(f"joint state refused: {fault}")
                self._warned = kind
            if self.session.active:
                self._stop_trial(fault)
            return False
        if self._warned:
            self.get_logger().info("joint states usable again")
            self._warned = ""
        self.state_fault = ""
        if self.session.active and self.tick_mode == "timer" and self.waiting_phase:
            self._lock_phase(arrival)
        return True

    def _tick_on_state(self) -> None:
        """joint_states mode: the tick whose instant the held state's stamp has reached (a robot
        publishing faster than the controller's rate is decimated; a stamp up to a tenth of a
        period early still counts)."""
        stamp = self.held[3]
        if self.t0 is None:
            self.t0 = stamp
        self._run_tick(int(math.floor((stamp - self.t0) / self.period + 0.1)), time.monotonic())

    def _lock_phase(self, arrival: float) -> None:
        """Timer mode: tick 0 a fraction `timer_phase` of a period after the states' arrival
        phase, the earliest (least delayed) of PHASE_STATES arrivals; then the timer's ticks follow
        one period apart, each between two states' arrivals."""
        arrivals = self.phase_arrivals
        arrivals.append(arrival)
        now = time.monotonic()
        if self.phase is None or self.phase < 0:
            self.waiting_phase = False
            self._begin(now)
            return
        if len(arrivals) < PHASE_STATES:
            return
        self.waiting_phase = False
        T = self.period
        a0 = arrivals[0]
        offsets = [(a - a0) - round((a - a0) / T) * T for a in arrivals]
        ref = a0 + min(offsets)  # a state's arrival instant, on the states' grid
        target = ref + self.phase * T
        target += math.ceil((now + 2e-4 - target) / T) * T  # the next such instant from now
        self.phase_timer.timer_period_ns = max(int((target - time.monotonic()) * 1e9), 10_000)
        self.phase_timer.reset()

    def _read(self, msg: JointState, now: float, received_ns: int = 0) -> str:
        """Takes the message's reading as the one held; else why it cannot be used."""
        names = list(msg.name)
        if len(set(names)) != len(names):
            self._names_seen = None
            twice = sorted({x for x in names if names.count(x) > 1})
            return f"{self.states_topic} names {', '.join(twice)} more than once: which reading is which is unknown"
        if names != self._names_seen:
            self._names_seen = names
            missing = [x for x in self.joint_names if x not in names]
            self._index = None if missing else np.array([names.index(x) for x in self.joint_names])
        if self._index is None:
            missing = [x for x in self.joint_names if x not in names]
            return f"joint {', '.join(missing)} missing from {self.states_topic} (it names {', '.join(names) or 'nothing'}; joint_names = {', '.join(self.joint_names)})"
        if len(msg.position) != len(names) or len(msg.velocity) != len(names):
            return (
                f"{self.states_topic} gives {len(msg.position)} positions and {len(msg.velocity)} velocities for {len(names)} names "
                "(the controller needs both: the robot's position and velocity state interfaces)"
            )
        pos = np.asarray(msg.position, dtype=float)[self._index]
        vel = np.asarray(msg.velocity, dtype=float)[self._index]
        bad = ~(np.isfinite(pos) & np.isfinite(vel))
        if bad.any():
            i = int(np.argmax(bad))
            return f"a reading that is not finite: {self.joint_names[i]} position {pos[i]}, velocity {vel[i]}"
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        self.held = (pos, vel, now, stamp)
        if self.session.active:
            self.trial_stats["states"] += 1
            wall = received_ns * 1e-9 if received_ns else time.time()
            if stamp > 0:
                self.trial_stats["transport"].append(wall - stamp)
            last = self.trial_stats["last_stamp"]
            if last is not None and stamp - last > 1.5 * self.period:
                self.trial_stats["stamp_gaps"] += int(round((stamp - last) / self.period)) - 1
            self.trial_stats["last_stamp"] = stamp
        return ""

    # ---- ticks ----

    def _on_timer(self) -> None:
        # the states that arrived before now first (the executor runs ready timers first)
        P.drain(self.sub, self._on_state)
        now_ns = time.monotonic_ns()
        now = now_ns * 1e-9
        if self.session.active:
            if self.tick_mode == "timer" and self.t0 is not None:
                # the tick on the timer's grid (a late call is still its own tick; rcl skips the
                # calls a timer later than a period missed, and the session counts them)
                until = self.timer.time_until_next_call()
                scheduled = now_ns + (until if until is not None else 0) - self.period_ns
                self.trial_stats["lateness"].append((now_ns - scheduled) * 1e-9)
                self._run_tick(int(round((scheduled - self.t0_ns) / self.period_ns)), now)
            elif self.t0 is None and self.held is not None and now - self.held[2] > self.timeout:
                self._stop_trial(self._stale_text(now))
            elif self.tick_mode == "joint_states" and self.held is not None and now - self.held[2] > self.timeout:
                self._stop_trial(self._stale_text(now))
            elif self.tick_mode == "joint_states" and now - self.last_tick_at > self.timeout:
                # states arrive but drive no tick (stamps that do not advance enough): the robot
                # would hold the last torque
                self._stop_trial(
                    f"no tick run for {now - self.last_tick_at:.4f} s (state_timeout_s = {self.timeout:g}): "
                    "the joint states arrive but their stamps do not reach the next tick"
                )
        elif self.publish_when_idle:
            self._publish(self.session._zero)

    def _on_phase(self) -> None:
        self.phase_timer.cancel()
        if self.session.active and self.t0 is None:
            self._begin(time.monotonic())

    def _begin(self, now: float) -> None:
        """Tick 0 now; the timer's ticks follow one period apart."""
        self.t0 = now
        self.timer.reset()
        self.t0_ns = time.monotonic_ns()
        self._run_tick(0, now)

    def _stale_text(self, now: float) -> str:
        return f"joint state stale: the last usable one arrived {now - self.held[2]:.4f} s ago (state_timeout_s = {self.timeout:g})"

    def _run_tick(self, k: int, now: float) -> None:
        s = self.session
        if self.state_fault:
            return self._stop_trial(self.state_fault)
        if self.held is None:
            return self._stop_trial(f"no joint state on {self.states_topic}")
        q, qdot, arrived, stamp = self.held
        age = now - arrived
        if age > self.timeout:
            return self._stop_trial(self._stale_text(now))
        if self.pub.get_subscription_count() == 0:
            return self._end_with(
                s.stop(f"no subscriber on {self.command_topic}: the robot is not listening to the commands (its effort controller inactive?)")
            )
        st = self.trial_stats
        u = s.tick(k, q, qdot)
        if u is None:
            return
        self.last_tick_at = time.monotonic()
        st["ticks"] += 1
        st["age"].append(age)
        if stamp == st["tick_stamp"]:
            st["repeated"] += 1
        st["tick_stamp"] = stamp
        if s.active:
            self._publish(u)
        else:
            # the last tick: its torque is not sent, the trial is over; zero goes out instead
            self.get_logger().info(f"trial {s.trial}: last tick {s.k} run; zero torque published in place of its torque (the trial is over)")
            self._end_with(u)

    def _publish(self, u: np.ndarray) -> None:
        if self.pub.get_subscription_count() == 0:
            return
        self.msg.data = u[self.command_order].tolist()
        self.pub.publish(self.msg)
        self.totals["commands_published"] += 1

    def _stop_trial(self, reason: str) -> None:
        """Stops the running trial: zero torque out first, then the record (whose log line says
        it was sent)."""
        self._publish(np.zeros(self.n))
        self._end_with(self.session.stop(reason))

    def _end_with(self, u: np.ndarray) -> None:
        """The trial has ended (stopped, or its last tick run): zero torque first, then learn."""
        self._publish(np.zeros(self.n))
        s = self.session
        try:
            s.finish()
        except (taskilc.ExperimentError, OSError, RuntimeError) as e:
            self.get_logger().error(f"trial {s.trial}: learning from its log failed: {e}")
            s.fail_learning(str(e))
        self.t0 = None
        self.waiting_phase = False
        self.phase_timer.cancel()
        outcome = s.outcomes[-1]
        missed = outcome.timing.get("skipped_ticks", 0)
        if self.tick_mode == "joint_states" and missed > 0.05 * max(outcome.tick, 1):
            self.get_logger().warning(
                f"trial {s.trial}: {missed} of {outcome.tick + 1} ticks had no joint state of their own: the states come "
                f"slower than {1.0 / self.period:g} Hz; use tick:=timer or a lower rate_hz"
            )
        self.result_pub.publish(String(data=json.dumps(outcome.to_dict(), default=float)))

    # ---- services ----

    def _on_start(self, request, response):
        s = self.session
        now = time.monotonic()
        why = ""
        if s.active:
            why = f"trial {s.trial} is running"
        elif s.done:
            why = f"all {s.trials} trials are done (run folder {s.out})"
        elif self.state_fault:
            why = f"the joint states cannot be used: {self.state_fault}"
        elif self.held is None:
            why = f"no joint state received on {self.states_topic} yet"
        elif now - self.held[2] > self.timeout:
            why = self._stale_text(now)
        elif self.pub.get_subscription_count() == 0:
            why = f"no subscriber on {self.command_topic}"
        if why:
            response.success = False
            response.message = why
            self.get_logger().warning(f"start refused: {why}")
            return response
        n = s.start()
        self._reset_trial_stats()
        self.t0 = None
        self.started_at = now
        self.last_tick_at = now
        self._trial_stamp = None
        self.waiting_phase = self.tick_mode == "timer"
        self.phase_arrivals: List[float] = []
        ff = s.feedforward_file.name if s.feedforward_file else "zeros"
        response.success = True
        response.message = f"trial {n} started (attempt {s.attempt}, feedforward {ff})"
        self.get_logger().info(response.message)
        return response

    def _on_stop(self, request, response):
        if not self.session.active:
            response.success = False
            response.message = "no trial is running"
            return response
        self._stop_trial("stopped by ~/stop_trial")
        response.success = True
        response.message = f"trial {self.session.trial} stopped"
        return response

    def _on_status(self, request, response):
        s = self.session
        response.success = True
        response.message = json.dumps(
            {
                "trial": s.trial,
                "active": s.active,
                "completed": s.completed,
                "trials": s.trials,
                "out": str(s.out),
                "period_s": self.period,
                "subscribers": self.pub.get_subscription_count(),
                **self.totals,
            }
        )
        return response

    # ---- measurements ----

    def _reset_trial_stats(self) -> None:
        self.trial_stats: Dict[str, Any] = {
            "ticks": 0,
            "states": 0,
            "repeated": 0,
            "stamp_gaps": 0,
            "age": [],
            "transport": [],
            "lateness": [],
            "last_stamp": None,
            "tick_stamp": None,
        }

    def _trial_timing(self) -> Dict[str, Any]:
        st = self.trial_stats
        return {
            "tick_mode": self.tick_mode,
            "ticks": st["ticks"],
            "states_received": st["states"],
            "states_lost": st["stamp_gaps"],
            "ticks_on_a_repeated_reading": st["repeated"],
            "reading_age": percentiles(st["age"]),
            "state_latency": percentiles(st["transport"]),
            "tick_lateness": percentiles(st["lateness"]),
        }

    def _log(self, level: str, text: str) -> None:
        # one call site per severity: rclpy's logger refuses a site whose severity changes
        if level == "error":
            self.get_logger().error(text)
        elif level == "warn":
            self.get_logger().warning(text)
        else:
            self.get_logger().info(text)


def main(args: Optional[List[str]] = None) -> None:
    # our own SIGINT and SIGTERM handling: the context must still be up to send zero torque
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    P.interrupt_on_signals()
    try:
        node = ControllerNode()
    except (Refused, P.ParameterError, taskilc.ExperimentError, ValueError) as e:
        print(f"taskilc_controller: {e}", file=sys.stderr, flush=True)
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
        _shutdown(node)


def _shutdown(node: ControllerNode) -> None:
    """Zero torque first (the robot holds the last command), then the trial's record, then the
    node's clean-up; the clean-up is bounded (0.2 s for the robot's acknowledgement), so further
    Ctrl-C or SIGTERM meanwhile are ignored rather than skip destroy_node."""
    import signal

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: None)
    sent = False
    try:
        node._publish(np.zeros(node.n))
        sent = node.pub.get_subscription_count() > 0
    except Exception as e:  # the context already down
        print(f"taskilc_controller: could not send zero torque at shutdown: {e}", file=sys.stderr, flush=True)
    try:
        if node.session.active:
            node.session.stop("the node was shut down" if sent else "the node was shut down, and zero torque could not be sent")
    except Exception as e:
        print(f"taskilc_controller: could not record the stopped trial: {e}", file=sys.stderr, flush=True)
    try:
        node.pub.wait_for_all_acked(rclpy.duration.Duration(seconds=0.2))
    except Exception:
        pass
    try:
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
