"""taskilc's controller driving MuJoCo: the paper's arm learns the Lissajous figure in a
physics engine that taskilc did not write.

MuJoCo integrates planar_arm.xml (the arm of Table I) with its own RK4 at 0.25 ms; taskilc's
Controller computes eq. 2 at 1 kHz from MuJoCo's joint state and its torque is held for the
millisecond (zero-order hold), as on a real robot; between trials Experiment.learn applies
eq. 3 to the logged joint angles and velocities. The same experiment (`rate-1000`: the
paper's gains with a 1 kHz digital controller) is then simulated by taskilc itself, and the
per-trial errors compared.

    python examples/mujoco/learn_in_mujoco.py [TRIALS]
"""

import pathlib
import sys

import mujoco
import numpy as np

import taskilc

HERE = pathlib.Path(__file__).resolve().parent
SUBSTEPS = 4  # MuJoCo steps of 0.25 ms per 1 ms controller tick


def mujoco_trials(exp, trials):
    model = mujoco.MjModel.from_xml_path(str(HERE / "planar_arm.xml"))
    assert model.nv == exp.robot.dof
    assert abs(model.opt.timestep * SUBSTEPS - exp.dt) < 1e-15
    data = mujoco.MjData(model)
    controller = exp.controller()
    assert controller.period_s == exp.dt  # one tick per grid sample
    n, samples = exp.robot.dof, exp.samples
    feedforward = None
    errors, tip_gap = [], 0.0
    for trial in range(1, trials + 1):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = exp.robot.q0
        log_q = np.empty((samples, n))
        log_qdot = np.empty((samples, n))
        for k in range(samples):
            log_q[k], log_qdot[k] = data.qpos, data.qvel
            data.qfrc_applied[:] = controller.torque_at_tick(k, data.qpos, data.qvel)
            if k + 1 < samples:
                for _ in range(SUBSTEPS):
                    mujoco.mj_step(model, data)
        # MuJoCo's tip is taskilc's tool position: the two models are the same arm
        mujoco.mj_kinematics(model, data)
        tip_gap = max(
            tip_gap,
            float(np.abs(data.site_xpos[0][:2] - exp.robot.tool_position(data.qpos)).max()),
        )
        t = np.arange(samples) * exp.dt
        learned = exp.learn({"t": t, "q": log_q, "qdot": log_qdot}, feedforward, trial=trial)
        errors.append(learned.metrics["rms_error_m"])
        feedforward = learned.feedforward
        controller.set_feedforward(feedforward)
    return errors, tip_gap


def main(trials=10):
    exp = taskilc.Experiment.preset("rate-1000")
    in_mujoco, tip_gap = mujoco_trials(exp, trials)
    run = exp.run(trials=trials, records="none")
    in_taskilc = [m["rms_error_m"] for m in run.metrics]
    substeps = run.summary["computed"]["substeps"]
    print(f"MuJoCo {mujoco.__version__} (RK4 at {1e3 * exp.dt / SUBSTEPS:g} ms) against taskilc's own "
          f"sampled-data simulation (RK4 at {1e3 * exp.dt / substeps:g} ms), both with the torque held "
          f"over each 1 ms tick; tip positions agree to {tip_gap:.1e} m")
    print("trial   MuJoCo rms (m)   taskilc rms (m)   relative difference")
    worst = 0.0
    for n, (a, b) in enumerate(zip(in_mujoco, in_taskilc), start=1):
        gap = abs(a - b) / b
        worst = max(worst, gap)
        print(f"{n:5}   {a:14.9e}   {b:15.9e}   {gap:.2e}")
    print(f"largest relative difference {worst:.2e} (the bound asked is 1e-2)")
    return in_mujoco, in_taskilc, tip_gap


if __name__ == "__main__":
    main(*map(int, sys.argv[1:2]))
