"""The seven-joint MJCF arm in MuJoCo and in taskilc: one file, two engines, the same trials.

MuJoCo compiles experiments/robots/arm7.xml itself (the links' inertias from their geoms, each
joint's armature on the diagonal of its mass matrix and its damping as a passive torque) and
integrates it with its own RK4 at taskilc's integration step; taskilc's Controller computes
eq. 2 (with the gravity compensation of eq. 26) at every RK4 stage, from the stage's state and
time, through MuJoCo's control callback, as taskilc's own continuous simulation does. Between
trials Experiment.learn applies eq. 3 to the logged joint states. taskilc then runs the same
experiment (`arm7-mjcf-circle`, its robot read from the same file by taskilc's MJCF reader),
and the two are compared sample by sample.

    python examples/mujoco/arm7_mjcf_in_mujoco.py [TRIALS]
"""

import pathlib
import sys

import mujoco
import numpy as np

import taskilc

ROOT = pathlib.Path(__file__).resolve().parents[2]


def mujoco_trials(exp, trials, substeps):
    model = mujoco.MjModel.from_xml_path(str(ROOT / "experiments" / "robots" / "arm7.xml"))
    assert model.nv == exp.robot.dof
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.timestep = exp.dt / substeps
    data = mujoco.MjData(model)
    controller = exp.controller()
    n, samples = exp.robot.dof, exp.samples
    tool = model.site("tool").id

    def control(m, d):
        # every RK4 stage: eq. 2 at the stage's state and time, applied as joint torques
        d.qfrc_applied[:] = controller.torque(d.time, d.qpos, d.qvel)

    mujoco.set_mjcb_control(control)
    feedforward, runs, tip_gap = None, [], 0.0
    try:
        for trial in range(1, trials + 1):
            mujoco.mj_resetData(model, data)
            data.qpos[:] = exp.robot.q0
            log_q, log_qdot = np.empty((samples, n)), np.empty((samples, n))
            for k in range(samples):
                log_q[k], log_qdot[k] = data.qpos, data.qvel
                if k + 1 < samples:
                    for _ in range(substeps):
                        mujoco.mj_step(model, data)
                    # the clock as taskilc's grid has it (MuJoCo adds the step each time)
                    data.time = (k + 1) * exp.dt
            mujoco.mj_kinematics(model, data)
            tip_gap = max(
                tip_gap,
                float(np.abs(data.site_xpos[tool] - exp.robot.tool_position(data.qpos)).max()),
            )
            t = np.arange(samples) * exp.dt
            learned = exp.learn({"t": t, "q": log_q, "qdot": log_qdot}, feedforward, trial=trial)
            runs.append((learned.metrics["rms_error_m"], log_q))
            feedforward = learned.feedforward
            controller.set_feedforward(feedforward)
    finally:
        mujoco.set_mjcb_control(None)
    return runs, tip_gap


def main(trials=3):
    exp = taskilc.Experiment.preset("arm7-mjcf-circle")
    run = exp.run(trials=trials, records="all")
    substeps = run.summary["computed"]["substeps"]
    in_mujoco, tip_gap = mujoco_trials(exp, trials, substeps)
    print(f"MuJoCo {mujoco.__version__} and taskilc, both RK4 at {1e3 * exp.dt / substeps:g} ms "
          f"with eq. 2 at every stage; tool points agree to {tip_gap:.1e} m")
    print("trial   MuJoCo rms (m)     taskilc rms (m)    largest |q difference| (rad)")
    worst = 0.0
    for n, ((rms, q), trial) in enumerate(zip(in_mujoco, run.trials), start=1):
        gap = float(np.abs(q - trial.q).max())
        worst = max(worst, gap)
        print(f"{n:5}   {rms:.12e}   {trial.metrics['rms_error_m']:.12e}   {gap:.2e}")
    return in_mujoco, run, tip_gap, worst


if __name__ == "__main__":
    main(*map(int, sys.argv[1:2]))
