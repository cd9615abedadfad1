"""MuJoCo as the robot: an MJCF arm integrated with MuJoCo's own step, driven by joint efforts held
over each update of a fixed rate (a zero-order hold), as mujoco_ros2_control drives it.

The simulated robot node (`taskilc_ros.sim`) and the in-process runs (`taskilc_ros.inprocess`)
share this class, so that a run over DDS and a run without it integrate the same physics.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

try:
    import mujoco
except ImportError as e:  # pragma: no cover - said on use
    mujoco = None
    _MUJOCO_ERROR = e


class Plant:
    """An MJCF model's hinge and slide joints, stepped by MuJoCo: `update(effort)` applies the
    efforts (N m, N) as generalized forces for one update period (`substeps` MuJoCo steps)."""

    def __init__(self, model_path: "str | Path", rate_hz: float, joint_names: Optional[Sequence[str]] = None):
        if mujoco is None:
            raise RuntimeError(f"the simulated robot needs MuJoCo (pip install mujoco): {_MUJOCO_ERROR}")
        self.model_path = Path(model_path)
        self.model = mujoco.MjModel.from_xml_path(str(self.model_path))
        self.data = mujoco.MjData(self.model)
        step = float(self.model.opt.timestep)
        if not (rate_hz > 0 and math.isfinite(rate_hz)):
            raise ValueError(f"rate_hz = {rate_hz}: must be positive")
        ratio = 1.0 / (rate_hz * step)
        self.substeps = int(round(ratio))
        if self.substeps < 1 or abs(ratio - self.substeps) > 1e-6 * ratio:
            raise ValueError(
                f"rate_hz = {rate_hz}: the update period {1.0 / rate_hz:g} s is not a whole number of "
                f"the model's timestep {step:g} s ({self.model_path.name})"
            )
        self.rate_hz = float(rate_hz)
        movable = [
            i
            for i in range(self.model.njnt)
            if int(self.model.jnt_type[i]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        ]
        if len(movable) != self.model.njnt or self.model.nq != self.model.nv:
            raise ValueError(f"{self.model_path}: only hinge and slide joints are simulated (no free or ball joints)")
        names = [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, i) or f"joint{i + 1}" for i in movable]
        self.file_joint_names: List[str] = names
        if joint_names is None or len(joint_names) == 0:
            joint_names = names
        unknown = [n for n in joint_names if n not in names]
        if unknown or len(joint_names) != len(names):
            raise ValueError(
                f"joint_names = {list(joint_names)}: the model {self.model_path.name} has the joints {names}"
            )
        self.joint_names = list(joint_names)
        order = [names.index(n) for n in self.joint_names]
        self._qpos = np.array([self.model.jnt_qposadr[movable[i]] for i in order])
        self._dof = np.array([self.model.jnt_dofadr[movable[i]] for i in order])
        self.dof = len(order)
        self.time = 0.0

    def reset(self, q0: Sequence[float]) -> None:
        """At rest at q0 (rad, in joint_names order), MuJoCo's data cleared."""
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (self.dof,):
            raise ValueError(f"q0 has {q0.size} entries, the model {self.dof} joints")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qpos] = q0
        mujoco.mj_forward(self.model, self.data)
        self.time = 0.0

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[self._qpos].copy()

    @property
    def qdot(self) -> np.ndarray:
        return self.data.qvel[self._dof].copy()

    def update(self, effort: Sequence[float]) -> None:
        """One update period with the efforts held (a zero-order hold)."""
        self.data.qfrc_applied[:] = 0.0
        self.data.qfrc_applied[self._dof] = effort
        for _ in range(self.substeps):
            mujoco.mj_step(self.model, self.data)
        self.time += 1.0 / self.rate_hz
