"""Trials on a robot, without ROS: taskilc's controller ticked with the robot's readings, each
trial logged in the format `taskilc learn` reads, the experiment's law learning the next
feedforward from that log, and the safety stops. The controller node (`taskilc_ros.controller`)
is this class behind ROS topics and services; the in-process runs (`taskilc_ros.inprocess`) tick
it directly, so both run the same code.

Files in the run folder (`out`):

- `trial-NN.csv`: trial NN's log (t, q1.., qdot1.., u1..), one row per grid sample at its
  nominal time (k times the grid's step), the reading the controller held at that sample;
- `feedforward-NN.csv`: the feedforward trial NN runs with, learned from trial NN-1's log by
  `Experiment.learn` (the file `taskilc learn --log trial-(NN-1).csv --feedforward
  feedforward-(NN-1).csv --out feedforward-NN.csv --trial NN-1` writes); trial 1 runs with zeros;
- `trial-NN-stopped-A.csv`: attempt A of trial NN, stopped by a safety check (the rows up to the
  stop); the trial is then repeated with the same feedforward;
- `trials.json`: one record per attempt (number, status, reason, errors, timing).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

import taskilc


class Refused(Exception):
    """A request (start a trial, a parameter) refused; the text says why."""


@dataclass
class Limits:
    """The safety checks of every tick. None: no check."""

    torque_nm: Optional[np.ndarray] = None  # a computed |u_i| beyond this stops the trial
    tracking_error_m: Optional[float] = None  # |x - x_d| beyond this stops it (the controller's latched stop)
    max_joint_speed_radps: Optional[float] = None  # a |qdot_i| beyond this stops it
    feedforward_n: Optional[float] = None  # each component of v_n clamped to +- this
    start_tolerance_rad: Optional[float] = 0.05  # |q - q(0)| at tick 0
    start_speed_radps: Optional[float] = 0.05  # |qdot| at tick 0


@dataclass
class Outcome:
    """How one attempt at a trial ended."""

    trial: int
    attempt: int
    status: str  # "learned" or "stopped"
    reason: str = ""
    tick: int = 0  # the last tick run
    t: float = 0.0
    metrics: Dict[str, Any] = field(default_factory=dict)
    verdict: str = ""
    files: Dict[str, str] = field(default_factory=dict)
    timing: Dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> Dict[str, Any]:
        return {
            "trial": self.trial,
            "attempt": self.attempt,
            "status": self.status,
            "reason": self.reason,
            "tick": self.tick,
            "t": self.t,
            "metrics": self.metrics,
            "verdict": self.verdict,
            "files": self.files,
            "timing": self.timing,
        }


def _fmt(x: float) -> str:
    # the shortest text that reads back to the same double, as taskilc writes its CSVs
    return repr(float(x))


def write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def load_experiment(spec: str, overrides: Sequence[str] = ()) -> taskilc.Experiment:
    """An experiment file, a built-in name, or one of this package's experiments
    (taskilc_ros/experiments/NAME.toml); `overrides` are `path=value` as `taskilc --set` takes
    them (the value in TOML: 6, 1.5, "PI", [1, 2])."""
    path = Path(spec).expanduser()
    if path.is_file():
        exp = taskilc.Experiment.load(path)
    elif spec in taskilc.presets():
        exp = taskilc.Experiment.preset(spec)
    else:
        own = Path(__file__).resolve().parent / "experiments" / f"{spec}.toml"
        if not own.is_file():
            raise Refused(
                f"experiment = {spec!r}: no such file, and not a built-in experiment "
                f"({', '.join(taskilc.presets())}) or one of taskilc_ros's ({', '.join(package_experiments())})"
            )
        exp = taskilc.Experiment.load(own)
    params = parse_overrides(overrides)
    return exp.with_params(params) if params else exp


def package_experiments() -> List[str]:
    return sorted(p.stem for p in (Path(__file__).resolve().parent / "experiments").glob("*.toml"))


def parse_overrides(overrides: Sequence[str]) -> Dict[str, Any]:
    """`path=value` items as a dict for Experiment.with_params: a value is a number, true or
    false, a JSON list or string ("PI", [1, 2]), else the bare text as a string."""
    params: Dict[str, Any] = {}
    for item in overrides:
        if not item:
            continue
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key:
            raise Refused(f"set = {item!r}: expected PATH=VALUE, e.g. learning.phi=6")
        if value in ("true", "false"):
            params[key] = value == "true"
            continue
        try:
            params[key] = json.loads(value)
        except ValueError:
            params[key] = value.strip("'")
    return params


def experiment_value(exp: taskilc.Experiment, path: str) -> Any:
    node: Any = exp.to_dict()
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


TRACKING_ERROR_LIMIT_M = 0.1  # the default tracking-error stop (m)


def experiment_torque_limit(exp: taskilc.Experiment) -> Optional[np.ndarray]:
    """The experiment's own torque limit, one per joint: its `[plant] torque_limit_nm` (one value
    or one per joint), None when it has none. (A URDF's effort limits, enforced with
    `robot.limits = "enforce"`, are not exposed by taskilc's Python API: give torque_limit_nm.)"""
    t = experiment_value(exp, "plant.torque_limit_nm")
    if t is None:
        return None
    a = np.asarray(t, dtype=float).reshape(-1)
    n = exp.robot.dof
    if a.size == 1:
        a = np.full(n, float(a[0]))
    if a.size != n or not np.all(np.isfinite(a)) or not np.all(a > 0):
        return None
    return a


def default_limits(exp: taskilc.Experiment) -> Limits:
    """The checks the nodes make unless told otherwise: the tracking error beyond 0.1 m, the
    joint speed beyond the experiment's runaway limit (simulation.max_joint_speed_radps), the
    start within 0.05 rad and 0.05 rad/s of q(0) at rest; the torque beyond the experiment's
    `[plant] torque_limit_nm` when it has one (else no torque limit)."""
    speed = experiment_value(exp, "simulation.max_joint_speed_radps")
    return Limits(
        torque_nm=experiment_torque_limit(exp),
        tracking_error_m=TRACKING_ERROR_LIMIT_M,
        max_joint_speed_radps=float(speed) if speed else None,
    )


def resolve_joint_names(
    kind: Optional[str], robot_names: Sequence[str], joint_names: Sequence[str], command_joint_names: Sequence[str]
) -> tuple:
    """The controller's joint names: (the JointState names of the robot's joints in the robot's
    order, the command array's names in its order, the index into the robot's order of each
    command entry). A URDF/MJCF robot's `joint_names` are its file's names in any order (read
    back in the file's order); other robots' are labels for q1..qn in order. The command order
    defaults to `joint_names` as given."""
    robot_names = list(robot_names)
    n = len(robot_names)
    given = list(joint_names) or robot_names
    if len(given) != n or len(set(given)) != n:
        raise Refused(f"joint_names = {given}: the robot has {n} joints ({', '.join(robot_names)}), one distinct name each")
    names = given
    if kind in ("urdf", "mjcf"):
        unknown = [x for x in given if x not in robot_names]
        if unknown:
            raise Refused(
                f"joint_names: {', '.join(unknown)} not joints of the robot's {kind.upper()} file; its joints are {', '.join(robot_names)}"
            )
        names = robot_names  # the file's names, in the robot's order
    cmd = list(command_joint_names) or given
    if len(cmd) != n or sorted(cmd) != sorted(names):
        raise Refused(f"command_joint_names = {cmd}: must list each of the joints {', '.join(names)} once")
    return names, cmd, np.array([names.index(x) for x in cmd])


class TrialSession:
    """The trials of one run: `start()`, then `tick(k, q, qdot)` at every controller tick k
    (t = k times the controller's period) until `active` is false; `stop(reason)` ends a trial
    early. Every tick returns the torque to send (zeros once the trial has stopped); at the last
    tick the trial is logged and learned from, and the next trial runs with what was learned."""

    def __init__(
        self,
        experiment: taskilc.Experiment,
        out: "str | Path",
        trials: Optional[int] = None,
        limits: Optional[Limits] = None,
        log: Optional[Callable[[str, str], None]] = None,
    ):
        self.exp = experiment
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.trials = int(trials if trials is not None else experiment.trials)
        if self.trials < 1:
            raise Refused(f"trials = {self.trials}: must be at least 1")
        self.log = log or (lambda level, text: print(f"[{level}] {text}", flush=True))
        self.controller = experiment.controller()
        self.n = self.controller.dof
        self.period = self.controller.period_s
        self.dt = experiment.dt
        self.per_tick = int(round(self.period / self.dt))
        self.samples = experiment.samples
        self.ticks = -(-self.samples // self.per_tick)  # ticks per trial
        self.q0 = np.asarray(experiment.robot.q0, dtype=float)
        self.active = False
        self.limits = Limits()
        self.set_limits(limits or Limits())
        self.width = max(2, len(str(self.trials)))
        self.trial = 0  # the trial running, or the last one run
        self.attempt = 0
        self.completed = 0
        self.active = False
        self.outcomes: List[Outcome] = []
        self.feedforward_file: Optional[Path] = None  # what the next trial runs with
        self.history: List[float] = []  # rms error of each learned trial
        self._zero = np.zeros(self.n)
        self._pending: Optional[tuple] = None
        # the caller's measurements of a trial (message timing), merged into its record
        self.timing_hook: Optional[Callable[[], Dict[str, Any]]] = None

    # ---- set-up ----

    def set_limits(self, limits: Limits) -> None:
        """New limits, for the next trial (refused while one runs)."""
        if self.active:
            raise Refused("the limits change between trials, not during one")
        if limits.torque_nm is not None:
            t = np.asarray(limits.torque_nm, dtype=float).reshape(-1)
            if t.size == 1:
                t = np.full(self.n, float(t[0]))
            if t.size != self.n or not np.all(t > 0) or not np.all(np.isfinite(t)):
                raise Refused(f"torque_limit_nm = {list(t)}: one positive limit, or one per joint ({self.n})")
            limits.torque_nm = t
        for name in ("tracking_error_m", "max_joint_speed_radps", "feedforward_n", "start_tolerance_rad", "start_speed_radps"):
            v = getattr(limits, name)
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise Refused(f"{name} = {v}: must be positive (or unset)")
        # the torque check is this class's (a stop, not a clamp); the others are the controller's
        self.controller.set_limits(
            torque_nm=None, feedforward_n=limits.feedforward_n, tracking_error_m=limits.tracking_error_m
        )
        self.limits = limits

    def name(self, kind: str, trial: int, suffix: str = "") -> Path:
        return self.out / f"{kind}-{trial:0{self.width}d}{suffix}.csv"

    @property
    def done(self) -> bool:
        return self.completed >= self.trials

    # ---- a trial ----

    def start(self) -> int:
        """Starts the next trial (tick 0 next); returns its number."""
        if self.active:
            raise Refused(f"trial {self.trial} is running")
        if self.done:
            raise Refused(f"all {self.trials} trials are done (run folder {self.out})")
        next_trial = self.completed + 1
        self.attempt = self.attempt + 1 if next_trial == self.trial else 1
        self.trial = next_trial
        self.controller.reset()
        self.Q = np.zeros((self.samples, self.n))
        self.QD = np.zeros((self.samples, self.n))
        self.U = np.zeros((self.samples, self.n))
        self.k = -1  # the last tick run
        self._pending = None
        self.skipped = 0
        self.max_error = 0.0
        self.active = True
        return self.trial

    def _fill(self, k0: int, k1: int, q, qdot, u) -> None:
        """Rows of ticks k0..k1 (inclusive): the reading held and the torque sent."""
        r0 = k0 * self.per_tick
        r1 = min(self.samples, (k1 + 1) * self.per_tick)
        self.Q[r0:r1] = q
        self.QD[r0:r1] = qdot
        self.U[r0:r1] = u

    def tick(self, k: int, q: Sequence[float], qdot: Sequence[float]) -> Optional[np.ndarray]:
        """The torque for tick k from the reading (q, qdot) (rad, rad/s, the robot's joint
        order); None for a tick already run (send nothing new). Zeros when the trial stops."""
        if not self.active:
            return self._zero
        if k <= self.k:
            return None
        q = np.asarray(q, dtype=float)
        qdot = np.asarray(qdot, dtype=float)
        if self.k < 0 and k > 0:
            # the first tick came late: the rows before it hold this first reading
            self.skipped += k
            self._fill(0, k - 1, q, qdot, self._zero)
        elif k > self.k + 1:
            # ticks missed (a late timer or lost readings): the robot held the last command
            self.skipped += k - self.k - 1
            last = min(self.samples - 1, self.k * self.per_tick)
            self._fill(self.k + 1, k - 1, self.Q[last], self.QD[last], self.U[last])
        k = min(k, self.ticks - 1)
        t = k * self.period
        # safety on the reading: finite, at q(0) at the start, speeds within the limit
        bad = [i for i in range(self.n) if not (math.isfinite(q[i]) and math.isfinite(qdot[i]))] if q.size == self.n else []
        if q.size != self.n or qdot.size != self.n:
            return self._stop(k, t, f"a reading of {q.size} angles and {qdot.size} speeds, the robot has {self.n} joints")
        if bad:
            i = bad[0]
            return self._stop(k, t, f"a reading that is not finite: q{i + 1} = {q[i]}, qdot{i + 1} = {qdot[i]}")
        if self.k < 0:
            lim = self.limits
            off = np.abs(q - self.q0)
            if lim.start_tolerance_rad is not None and off.max() > lim.start_tolerance_rad:
                i = int(off.argmax())
                return self._stop(
                    k, t, f"the robot is not at q(0): q{i + 1} is {off[i]:.4g} rad from it (start_tolerance_rad = {lim.start_tolerance_rad:g})"
                )
            if lim.start_speed_radps is not None and np.abs(qdot).max() > lim.start_speed_radps:
                i = int(np.abs(qdot).argmax())
                return self._stop(
                    k, t, f"the robot is not at rest: qdot{i + 1} = {qdot[i]:.4g} rad/s (start_speed_radps = {lim.start_speed_radps:g})"
                )
        if self.limits.max_joint_speed_radps is not None:
            over = np.abs(qdot) > self.limits.max_joint_speed_radps
            if over.any():
                i = int(np.argmax(over))
                return self._stop(
                    k, t, f"joint speed qdot{i + 1} = {qdot[i]:.4g} rad/s beyond max_joint_speed_radps = {self.limits.max_joint_speed_radps:g}"
                )
        try:
            u = self.controller.torque_at_tick(k, q, qdot)
        except taskilc.ControlError as e:
            return self._stop(k, t, f"the controller refused the tick (code {e.code}): {e}")
        if self.limits.torque_nm is not None:
            over = np.abs(u) > self.limits.torque_nm
            if over.any():
                i = int(np.argmax(over))
                return self._stop(k, t, f"torque u{i + 1} = {u[i]:.4g} N m beyond torque_limit_nm = {self.limits.torque_nm[i]:g}")
        self._fill(k, k, q, qdot, u)
        self.k = k
        if k == self.ticks - 1:
            # the trial is over: the caller sends zero torque, then finish() learns
            self.active = False
            self._pending = (k, t)
        return u

    def finish(self) -> None:
        """After the last tick: logs the trial and learns the next feedforward from the log."""
        if self._pending is not None:
            k, t = self._pending
            self._pending = None
            self._finish(k, t)

    def fail_learning(self, reason: str) -> None:
        """Learning from the trial's log failed: the trial counts as stopped."""
        self._stop(self.k, self.k * self.period, f"learning from the log failed: {reason}")

    def stop(self, reason: str) -> np.ndarray:
        """Ends the running trial early (a fault seen outside the tick); zeros to send."""
        if self.active:
            k = max(self.k, 0)
            self._stop(k, k * self.period, reason)
        return self._zero

    # ---- ending ----

    def _stop(self, k: int, t: float, reason: str) -> np.ndarray:
        self.active = False
        rows = min(self.samples, max(self.k + 1, 0) * self.per_tick)
        path = self.name("trial", self.trial, f"-stopped-{self.attempt}")
        self._write_log(path, rows)
        outcome = Outcome(
            self.trial,
            self.attempt,
            "stopped",
            reason,
            tick=k,
            t=t,
            files={"log": path.name},
            timing=self._timing(),
        )
        self.outcomes.append(outcome)
        self.log(
            "error",
            f"trial {self.trial} (attempt {self.attempt}) stopped at t = {t:.3f} s (tick {k}): {reason}; "
            f"zero torque sent; the trial is repeated with the same feedforward ({path.name})",
        )
        self._write_summary()
        return self._zero

    def _write_log(self, path: Path, rows: int) -> None:
        n = self.n
        head = ["t"] + [f"q{i + 1}" for i in range(n)] + [f"qdot{i + 1}" for i in range(n)] + [f"u{i + 1}" for i in range(n)]
        lines = [",".join(head)]
        for r in range(rows):
            vals = [r * self.dt, *self.Q[r], *self.QD[r], *self.U[r]]
            lines.append(",".join(map(_fmt, vals)))
        write_atomic(path, "\n".join(lines) + "\n")

    def _finish(self, k: int, t: float) -> None:
        log = self.name("trial", self.trial)
        self._write_log(log, self.samples)
        ff_in = self.feedforward_file
        learned = self.exp.learn(log, ff_in, trial=self.trial)
        ff_out = self.name("feedforward", self.trial + 1)
        learned.write(ff_out)
        self.controller.set_feedforward(learned.feedforward)
        self.feedforward_file = ff_out
        m = dict(learned.metrics)
        rms = float(m["rms_error_m"])
        if not self.history:
            verdict = "the first trial"
        else:
            fall = self.history[0] / rms if rms > 0 else math.inf
            trend = "falling" if rms < self.history[-1] else "rising"
            verdict = f"{trend}: {fall:.3g} times lower than trial 1" if fall >= 1 else f"{trend}: {1 / fall:.3g} times trial 1"
        self.history.append(rms)
        self.completed = self.trial
        outcome = Outcome(
            self.trial,
            self.attempt,
            "learned",
            tick=k,
            t=t,
            metrics=m,
            verdict=verdict,
            files={"log": log.name, "feedforward_in": ff_in.name if ff_in else "", "feedforward_out": ff_out.name},
            timing=self._timing(),
        )
        self.outcomes.append(outcome)
        self.log(
            "info",
            f"trial {self.trial}: rms error {rms:.4e} m, max {m['max_error_m']:.4e} m, final {m['final_error_m']:.4e} m ({verdict}); "
            f"wrote {log.name}, {ff_out.name}" + (f"; {self.skipped} ticks missed" if self.skipped else ""),
        )
        if self.done:
            self.log("info", f"all {self.trials} trials done: rms error {self.history[0]:.4e} m at trial 1, {rms:.4e} m at trial {self.trial}")
        self._write_summary()

    def _timing(self) -> Dict[str, Any]:
        timing: Dict[str, Any] = {"skipped_ticks": self.skipped}
        if self.timing_hook is not None:
            timing.update(self.timing_hook())
        return timing

    def _write_summary(self) -> None:
        data = {
            "experiment": self.exp.name,
            "source": self.exp.source,
            "trials": self.trials,
            "completed": self.completed,
            "period_s": self.period,
            "dt_s": self.dt,
            "samples": self.samples,
            "outcomes": [o.to_dict() for o in self.outcomes],
        }
        write_atomic(self.out / "trials.json", json.dumps(data, indent=1, default=float) + "\n")
