"""The operator's side: run the controller node's trials one after another, resetting the robot
between them (the simulated robot's `~/reset`, or, with `--reset ''`, a prompt to press Enter once
you have brought the robot back yourself), until the asked number of trials has completed (a
stopped trial is run again, up to `--attempts` times), with bounded waits and retries for the
service calls.

    taskilc-ros-trials [--trials N] [--attempts 3] [--controller /taskilc_controller] [--reset /taskilc_sim/reset]
"""

from __future__ import annotations

import argparse
import json
import queue
import sys
import time
from typing import Any, Callable, Dict, List, Optional

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from std_srvs.srv import Trigger


class OperatorError(RuntimeError):
    pass


class Operator:
    """Calls the controller's services and waits for its trial results, spinning its own node."""

    def __init__(self, node: Node, controller: str = "/taskilc_controller", reset: Optional[str] = "/taskilc_sim/reset"):
        self.node = node
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)
        self.controller = controller.rstrip("/")
        self.start_client = node.create_client(Trigger, f"{self.controller}/start_trial")
        self.stop_client = node.create_client(Trigger, f"{self.controller}/stop_trial")
        self.status_client = node.create_client(Trigger, f"{self.controller}/status")
        self.reset_client = node.create_client(Trigger, reset) if reset else None
        self.results: "queue.Queue[Dict[str, Any]]" = queue.Queue()
        self.last_reset: Dict[str, Any] = {}
        self.watch: Optional[Callable[[], None]] = None  # called while waiting: raises when a node has died  # what the robot's reset reported (the timing since the one before)
        self.result_sub = node.create_subscription(
            String,
            f"{self.controller}/trial_result",
            lambda m: self.results.put(json.loads(m.data)),
            QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE),
        )

    def spin_until(self, done: Callable[[], bool], timeout: float, what: str) -> None:
        end = time.monotonic() + timeout
        while not done():
            if self.watch is not None:
                self.watch()
            if time.monotonic() > end:
                raise OperatorError(f"timed out after {timeout:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.02)

    def wait_ready(self, timeout: float = 30.0) -> None:
        """The services up and the result topic matched."""
        clients = [self.start_client, self.stop_client, self.status_client] + ([self.reset_client] if self.reset_client else [])
        for c in clients:
            self.spin_until(c.service_is_ready, timeout, f"the service {c.service_name}")
        self.spin_until(lambda: self.result_sub.get_publisher_count() > 0, timeout, f"{self.controller}/trial_result")
        # and the controller hears the robot's states and the robot listens to its commands
        end = time.monotonic() + timeout
        while True:
            s = self.status()
            if s["states_received"] > 0 and s["subscribers"] > 0:
                return
            if time.monotonic() > end:
                raise OperatorError(f"the controller has no joint states or no command subscriber after {timeout:g} s: {s}")
            pause = time.monotonic() + 0.1
            self.spin_until(lambda: time.monotonic() > pause, 1.0, "a pause")

    def call(self, client, timeout: float = 2.0, retries: int = 5) -> Trigger.Response:
        """A Trigger call with a bounded wait, repeated when the reply does not come."""
        for attempt in range(retries):
            future = client.call_async(Trigger.Request())
            try:
                self.spin_until(future.done, timeout, f"{client.service_name}")
                return future.result()
            except OperatorError:
                client.remove_pending_request(future)
        raise OperatorError(f"{client.service_name}: no reply in {retries} calls of {timeout:g} s")

    def reset(self) -> Dict[str, Any]:
        if self.reset_client is None:
            return {}
        r = self.call(self.reset_client)
        self.last_reset = json.loads(r.message) if r.message.startswith("{") else {"message": r.message}
        return self.last_reset

    def status(self) -> Dict[str, Any]:
        return json.loads(self.call(self.status_client).message)

    def start(self) -> str:
        r = self.call(self.start_client)
        if not r.success and not r.message.endswith("is running"):  # a retried call whose first reply was lost
            raise OperatorError(f"start refused: {r.message}")
        return r.message

    def stop(self) -> str:
        return self.call(self.stop_client).message

    def next_result(self, timeout: float) -> Dict[str, Any]:
        self.spin_until(lambda: not self.results.empty(), timeout, "the trial's result")
        return self.results.get()

    def run_trial(self, timeout: float, settle_s: float = 0.05, during: Optional[Callable[[], None]] = None) -> Dict[str, Any]:
        """Reset the robot, start a trial, wait for how it ended; `during` runs once the trial has
        started (a fault to inject)."""
        self.reset()
        end = time.monotonic() + settle_s
        self.spin_until(lambda: time.monotonic() > end, settle_s + 1.0, "the reset to settle")
        self.start()
        if during is not None:
            during()
        return self.next_result(timeout)


def main(argv: Optional[List[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--trials", type=int, default=0, help="trials to run (default: until the controller has run all)")
    parser.add_argument("--controller", default="/taskilc_controller", help="the controller node's name")
    parser.add_argument("--reset", default="/taskilc_sim/reset", help="a Trigger service that puts the robot at q(0) ('' for none)")
    parser.add_argument("--timeout", type=float, default=60.0, help="longest wait for a trial (s)")
    parser.add_argument("--attempts", type=int, default=3, help="stopped attempts of one trial before giving up")
    args, ros_args = parser.parse_known_args(argv)
    rclpy.init(args=ros_args)
    node = rclpy.create_node("taskilc_operator")
    op = Operator(node, args.controller, args.reset or None)
    try:
        op.wait_ready()
        status = op.status()
        todo = args.trials or (status["trials"] - status["completed"])
        completed = 0
        stopped = 0  # stopped attempts of the trial being run
        while completed < todo:
            if op.reset_client is None:
                # no reset service: the operator brings the robot back to q(0), at rest
                input(f"bring the robot to q(0), at rest, then press Enter to start the next trial ({completed + 1} of {todo}) ")
            result = op.run_trial(args.timeout)
            m = result.get("metrics", {})
            line = f"trial {result['trial']}: {result['status']}"
            line += f", rms error {m['rms_error_m']:.4e} m ({result['verdict']})" if m else f": {result['reason']}"
            print(line, flush=True)
            if result["status"] == "learned":
                completed += 1
                stopped = 0
            else:
                stopped += 1
                if stopped >= args.attempts:
                    raise OperatorError(f"trial {result['trial']} stopped {stopped} times in a row; giving up")
    except OperatorError as e:
        print(f"taskilc-ros-trials: {e}", file=sys.stderr)
        raise SystemExit(1)
    except (KeyboardInterrupt, EOFError):
        print("taskilc-ros-trials: interrupted", file=sys.stderr)
        raise SystemExit(130)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
