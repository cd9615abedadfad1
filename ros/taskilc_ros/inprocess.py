"""The nodes' trials without ROS: the controller's TrialSession ticked from a MuJoCo Plant in
one process, at the same rate and with the same hold as the simulated robot node, so that a run
over DDS can be compared with one where no message is ever late or lost.

The timing is the simulated robot's (and mujoco_ros2_control's with a command topic): at update
j the robot's state is read and published, the command it holds (the latest received, the
controller's answer to update j-1) is applied for the period, and the controller answers state j
before update j+1. So each torque acts one update after the reading it was computed from
(`delay_updates = 1`); 0 is the ideal digital controller of taskilc's own simulation.

    python -m taskilc_ros.inprocess EXPERIMENT MODEL.xml OUT [TRIALS] [DELAY_UPDATES]
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

import taskilc

from .plant import Plant
from .session import Limits, TrialSession, default_limits, load_experiment


def plant_for(exp: taskilc.Experiment, model: "str | Path", rate_hz: float) -> Plant:
    """The MJCF model's joints in the robot's order (by name when the file has the robot's
    names, else in the file's order)."""
    plant = Plant(model, rate_hz)
    names = list(exp.robot.joint_names)
    if sorted(names) == sorted(plant.file_joint_names):
        plant = Plant(model, rate_hz, joint_names=names)
    if plant.dof != exp.robot.dof:
        raise ValueError(f"{model}: {plant.dof} joints, the experiment's robot has {exp.robot.dof}")
    return plant


def run_in_process(
    experiment: "taskilc.Experiment | str",
    model: "str | Path",
    out: "str | Path",
    trials: Optional[int] = None,
    delay_updates: int = 1,
    limits: Optional[Limits] = None,
    log=None,
    late_fraction: float = 0.0,
    seed: int = 0,
) -> TrialSession:
    """Runs the trials; returns the session (outcomes, the errors in `history`).

    `late_fraction`: the share of the updates (drawn with `seed`) at which the controller's
    latest command has not arrived yet, as over a loaded network: the robot holds the command
    before it for that update and applies the newest at the next (the one in between is never
    applied) -- the pattern the simulated robot counts as "updates without a new command" and
    "commands overwritten"."""
    rng = np.random.default_rng(seed)
    exp = experiment if isinstance(experiment, taskilc.Experiment) else load_experiment(experiment)
    session = TrialSession(exp, out, trials, limits or default_limits(exp), log)
    plant = plant_for(exp, model, 1.0 / session.period)
    zero = np.zeros(plant.dof)
    while not session.done:
        plant.reset(exp.robot.q0)
        session.start()
        pending: List[np.ndarray] = [zero] * delay_updates
        held = zero
        k = 0
        while session.active:
            u = session.tick(k, plant.q, plant.qdot)
            pending.append(zero if u is None else u)
            due = pending.pop(0)  # the command that acts over this update
            if not (late_fraction and rng.random() < late_fraction):
                held = due  # else it is late: the robot holds the one before, and never applies it
            plant.update(held)
            k += 1
        session.finish()
        if session.outcomes[-1].status != "learned":
            raise RuntimeError(f"in-process trial {session.trial} stopped: {session.outcomes[-1].reason}")
    return session


def main(argv: Sequence[str] = sys.argv[1:]) -> None:
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        raise SystemExit(2)
    trials = int(argv[3]) if len(argv) > 3 else None
    delay = int(argv[4]) if len(argv) > 4 else 1
    run_in_process(argv[0], argv[1], argv[2], trials, delay)


if __name__ == "__main__":
    main()
