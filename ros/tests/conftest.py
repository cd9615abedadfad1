"""Fixtures for the ROS nodes' tests: every test gets a ROS domain of its own on the loopback
interface (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, ROS_DOMAIN_ID from the pid and a counter,
ROS_LOG_DIR in its temporary folder), starts the nodes as child processes with the whole
environment, talks to them from an rclpy context of its own, and leaves no process and no Fast
DDS shared-memory file behind. Without the ROS 2 wheels (or MuJoCo) the tests skip, saying what
to install."""

from __future__ import annotations

import itertools
import json
import os
import pathlib
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional

import pytest

ROS = pathlib.Path(__file__).resolve().parents[1]
REPO = ROS.parent
sys.path.insert(0, str(ROS))

WHEELS = "pip install 'ros-jazzy-rclpy[fastrtps]' ros-jazzy-sensor-msgs ros-jazzy-std-msgs ros-jazzy-std-srvs"
try:
    import rclpy
    import rclpy.executors
    from rclpy.context import Context

    ROS_MISSING = ""
except ImportError as e:  # the tests skip
    ROS_MISSING = f"rclpy is not importable ({e}): {WHEELS}"
try:
    import mujoco  # noqa: F401

    MUJOCO_MISSING = ""
except ImportError as e:
    MUJOCO_MISSING = f"mujoco is not importable ({e}): pip install mujoco"

_domains = itertools.count()
REPORT: List[str] = []  # measured numbers, printed at the end of the run


def report(line: str) -> None:
    REPORT.append(line)
    print(line, flush=True)


def pytest_terminal_summary(terminalreporter):
    if REPORT:
        terminalreporter.section("taskilc_ros: measured over DDS")
        for line in REPORT:
            terminalreporter.write_line(line)


def _taskilc_bin() -> Optional[pathlib.Path]:
    given = os.environ.get("TASKILC_BIN")
    if given:
        return pathlib.Path(given)
    path = REPO / "target" / "release" / "taskilc"
    return path if path.exists() else None


@pytest.fixture(scope="session")
def taskilc_bin() -> pathlib.Path:
    path = _taskilc_bin()
    if path is None or not path.exists():
        pytest.skip("the taskilc binary is needed (TASKILC_BIN, or cargo build --release -p taskilc-cli)")
    return path


def _shm_files() -> set:
    try:
        return {p for p in os.listdir("/dev/shm") if p.startswith(("fastrtps_", "fast_datasharing", "sem.fastrtps_"))}
    except OSError:
        return set()


# the nodes run at normal priority unless TASKILC_ROS_PRIORITY asks for SCHED_FIFO: with the
# kernel's realtime throttling off (sched_rt_runtime_us = 1000000 here) a spinning FIFO thread
# could take a core from everything else
PRIORITY = os.environ.get("TASKILC_ROS_PRIORITY", "0")


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when the test process dies (PR_SET_PDEATHSIG), so a
    killed pytest leaves no node running."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG = 1


class Proc:
    """A node in a child process, its output in a file; it dies with the test process."""

    def __init__(self, name: str, module: str, ros_args: List[str], env: Dict[str, str], folder: pathlib.Path):
        self.name = name
        self.log_path = folder / f"{name}.log"
        self._log = open(self.log_path, "w")
        self.popen = subprocess.Popen(
            [sys.executable, "-m", module, "--ros-args", "-r", f"__node:={name}", *ros_args],
            env=env,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            cwd=folder,
            preexec_fn=_die_with_parent,
        )

    def alive(self) -> bool:
        return self.popen.poll() is None

    def text(self) -> str:
        self._log.flush()
        return self.log_path.read_text()

    def pause(self) -> None:
        os.kill(self.popen.pid, signal.SIGSTOP)

    def resume(self) -> None:
        os.kill(self.popen.pid, signal.SIGCONT)

    def stop(self) -> None:
        if self.alive():
            os.kill(self.popen.pid, signal.SIGCONT)
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout=10)
        self._log.close()


class RosWorld:
    """One test's ROS domain: its environment, its nodes, its own rclpy context."""

    def __init__(self, folder: pathlib.Path):
        self.folder = folder
        self.domain = 1 + (os.getpid() * 7 + next(_domains) * 13) % 100  # 1..100
        env = dict(os.environ)
        env.update(
            {
                "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
                "ROS_DOMAIN_ID": str(self.domain),
                "ROS_LOG_DIR": str(folder / "ros-log"),
                "PYTHONPATH": os.pathsep.join([str(ROS), *filter(None, [os.environ.get("PYTHONPATH")])]),
                "PYTHONUNBUFFERED": "1",
            }
        )
        env.pop("ROS_LOCALHOST_ONLY", None)
        env.pop("RMW_IMPLEMENTATION", None)
        self.env = env
        self.procs: List[Proc] = []
        self._saved = {k: os.environ.get(k) for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "ROS_LOG_DIR")}
        for k in self._saved:
            os.environ[k] = env[k]
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = rclpy.create_node(f"taskilc_test_{os.getpid()}", context=self.context)
        self._executor = None

    @property
    def executor(self):
        """The test node's executor (the operator's, when there is one)."""
        if self._executor is None:
            self._executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
            self._executor.add_node(self.node)
        return self._executor

    def launch(self, name: str, module: str, *ros_args: str) -> Proc:
        p = Proc(name, module, list(ros_args), self.env, self.folder)
        self.procs.append(p)
        return p

    def operator(self, controller: str = "/taskilc_controller", reset: Optional[str] = "/taskilc_sim/reset"):
        from taskilc_ros.client import Operator

        op = Operator(self.node, controller, reset)
        op.watch = self.check_alive
        if self._executor is not None:
            op.executor = self._executor
        else:
            self._executor = op.executor
        return op

    def parameter_client(self, node: str, timeout: float = 10.0):
        """The node's set_parameters client, created once and waited for (before the trials, so
        that a fault set during one lands without a discovery delay)."""
        from rcl_interfaces.srv import SetParameters

        if not hasattr(self, "_param_clients"):
            self._param_clients = {}
        client = self._param_clients.get(node)
        if client is None:
            client = self.node.create_client(SetParameters, f"{node}/set_parameters")
            self._param_clients[node] = client
        end = time.monotonic() + timeout
        while not client.service_is_ready():
            if time.monotonic() > end:
                raise AssertionError(f"{node}/set_parameters not available")
            self.executor.spin_once(timeout_sec=0.02)
        return client

    def set_parameter(self, node: str, name: str, value, timeout: float = 5.0) -> None:
        """Sets a node's parameter through its set_parameters service (with retries)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        client = self.parameter_client(node, timeout)
        executor = self.executor
        for _ in range(5):
            req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
            future = client.call_async(req)
            end = time.monotonic() + 2.0
            while not future.done() and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.02)
            if future.done():
                result = future.result().results[0]
                assert result.successful, f"{node}: {name} = {value!r} refused: {result.reason}"
                return
            client.remove_pending_request(future)
        raise AssertionError(f"{node}/set_parameters: no reply")

    def check_alive(self) -> None:
        for p in self.procs:
            if not p.alive() and not getattr(p, "expected_exit", False):
                raise AssertionError(f"the node {p.name} exited ({p.popen.returncode}):\n{p.text()[-3000:]}")

    def close(self) -> None:
        for p in self.procs:
            p.stop()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        for k, v in self._saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture
def ros(tmp_path):
    if ROS_MISSING:
        pytest.skip(ROS_MISSING)
    if MUJOCO_MISSING:
        pytest.skip(MUJOCO_MISSING)
    before = _shm_files()
    world = RosWorld(tmp_path)
    try:
        yield world
    finally:
        world.close()
        # Fast DDS's shared-memory segments of the nodes that exited uncleanly (SIGKILL):
        # `fastdds shm clean` removes those no live process holds
        tool = pathlib.Path(sys.prefix) / "tools" / "fastdds" / "fastdds.py"
        if _shm_files() - before and tool.exists():
            subprocess.run([sys.executable, str(tool), "shm", "clean"], env=world.env, capture_output=True, timeout=30)


def print_json(title: str, data) -> None:
    print(f"{title}: {json.dumps(data, indent=1, default=float)}", flush=True)
