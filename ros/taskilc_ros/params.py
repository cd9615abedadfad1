"""ROS parameters declared with a description and read with a check, numbers given as integers or
floats alike (`rate_hz:=250` and `rate_hz:=250.0`), lists as lists."""

from __future__ import annotations

import math
from typing import Any, List, Optional

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node


class ParameterError(ValueError):
    pass


def declare(node: Node, name: str, default: Any, description: str, read_only: bool = False) -> None:
    node.declare_parameter(
        name,
        default,
        ParameterDescriptor(description=description, dynamic_typing=True, read_only=read_only),
    )


def value(node: Node, name: str) -> Any:
    return node.get_parameter(name).value


def as_float(name: str, v: Any, *, positive: bool = False, allow_zero: bool = True) -> Optional[float]:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ParameterError(f"{name} = {v!r}: expected a number")
    x = float(v)
    if not math.isfinite(x) or (positive and (x < 0 or (x == 0 and not allow_zero))):
        raise ParameterError(f"{name} = {v!r}: expected a positive number")
    return x


def as_int(name: str, v: Any, minimum: int = 0) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise ParameterError(f"{name} = {v!r}: expected an integer of at least {minimum}")
    return int(v)


def as_str(name: str, v: Any) -> str:
    if v is None:
        return ""
    if not isinstance(v, str):
        raise ParameterError(f"{name} = {v!r}: expected a string")
    return v


def as_bool(name: str, v: Any) -> bool:
    if not isinstance(v, bool):
        raise ParameterError(f"{name} = {v!r}: expected true or false")
    return v


def as_str_list(name: str, v: Any) -> List[str]:
    if v is None or v == "":
        return []
    if isinstance(v, str):
        return [v]
    try:
        items = list(v)
    except TypeError:
        raise ParameterError(f"{name} = {v!r}: expected a list of strings") from None
    if not all(isinstance(x, str) for x in items):
        raise ParameterError(f"{name} = {v!r}: expected a list of strings")
    return [x for x in items if x != ""]


def as_float_list(name: str, v: Any) -> List[float]:
    if v is None:
        return []
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return [float(v)]
    try:
        items = list(v)
    except TypeError:
        raise ParameterError(f"{name} = {v!r}: expected a list of numbers") from None
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in items):
        raise ParameterError(f"{name} = {v!r}: expected a list of numbers")
    return [float(x) for x in items]


def settle_process(node: Node, priority: int) -> None:
    """Before spinning: the start-up's objects out of the garbage collector's sight (a full
    collection of them takes 10-20 ms, longer than a tick), and with priority > 0 the process
    scheduled SCHED_FIFO at that priority, as ros2_control's controller manager runs."""
    import gc
    import os

    gc.collect()
    gc.freeze()
    if priority > 0:
        # every thread of the process: the middleware's receiving threads deliver the messages
        try:
            tasks = [int(t) for t in os.listdir("/proc/self/task")]
        except OSError:
            tasks = [0]
        # SCHED_RESET_ON_FORK: a process the node starts does not inherit the priority
        policy = os.SCHED_FIFO | getattr(os, "SCHED_RESET_ON_FORK", 0)
        try:
            for tid in tasks:
                os.sched_setscheduler(tid, policy, os.sched_param(priority))
            node.get_logger().info(f"scheduled SCHED_FIFO at priority {priority} ({len(tasks)} threads)")
        except (OSError, AttributeError) as e:
            node.get_logger().warning(f"realtime_priority = {priority}: not allowed here ({e}); running at normal priority")


def drain(sub, callback) -> int:
    """Runs `callback(msg, info)` on the messages waiting on `sub` now: a timer's callback that
    the executor picked before a message that arrived in time still sees the message (the
    executor runs ready timers first). Returns how many there were."""
    n = 0
    if sub is None:
        return 0
    while True:
        with sub.handle:
            taken = sub.handle.take_message(sub.msg_type, sub.raw)
        if taken is None:
            return n
        callback(taken[0], taken[1])
        n += 1


def received_ns(info) -> int:
    """The middleware's reception time of a message (ns, system clock), 0 when not given."""
    try:
        return int(info["received_timestamp"])
    except (KeyError, TypeError, ValueError):
        return 0


def interrupt_on_signals() -> None:
    """SIGINT and SIGTERM as Ctrl-C, a KeyboardInterrupt in the spinning thread, so that the
    node's own shutdown (zero torque, the middleware's files) runs; also when the node was
    started in the background, where SIGINT comes ignored."""
    import signal

    def handler(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
