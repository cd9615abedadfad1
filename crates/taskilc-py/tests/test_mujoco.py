"""MuJoCo as the plant: taskilc's controller at 1 kHz with a zero-order hold, MuJoCo's RK4,
learning between trials from the logged joint states; the per-trial errors match taskilc's
own sampled-data simulation of the same experiment within 1 % over 10 trials."""

import runpy

import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="MuJoCo is not installed: pip install mujoco to run the independent plant"
)


def test_mujoco_plant_matches_taskilcs_simulation(repo):
    example = runpy.run_path(str(repo / "examples" / "mujoco" / "learn_in_mujoco.py"))
    in_mujoco, in_taskilc, tip_gap = example["main"](10)
    assert tip_gap < 1e-12  # the same arm: MuJoCo's tip site is taskilc's tool position
    assert len(in_mujoco) == 10
    for n, (a, b) in enumerate(zip(in_mujoco, in_taskilc), start=1):
        assert abs(a - b) <= 0.01 * b, f"trial {n}: MuJoCo {a:.6e} m, taskilc {b:.6e} m"
        # the bound the issue asks is 1 %; the two integrate the same equations with the same
        # RK4 step, so they agree to round-off, and a model error of a tenth of a percent shows
        assert abs(a - b) <= 1e-9 * b, f"trial {n}: MuJoCo {a:.9e} m, taskilc {b:.9e} m"
    # and it learned: ten times lower by trial 10
    assert in_mujoco[-1] < 0.1 * in_mujoco[0]


def test_the_mjcf_arm_in_mujoco_is_the_mjcf_arm_in_taskilc(repo):
    # one MJCF file compiled by MuJoCo (inertias from geoms, armature, damping) and read by
    # taskilc's reader, both integrated by RK4 at the same step with eq. 2 at every stage
    example = runpy.run_path(str(repo / "examples" / "mujoco" / "arm7_mjcf_in_mujoco.py"))
    in_mujoco, run, tip_gap, worst = example["main"](3)
    assert tip_gap < 1e-12
    assert worst < 1e-9, f"the joint angles part by {worst:.2e} rad"
    for n, ((rms, _), trial) in enumerate(zip(in_mujoco, run.trials), start=1):
        ours = trial.metrics["rms_error_m"]
        assert abs(rms - ours) <= 1e-9 * ours, f"trial {n}: MuJoCo {rms:.12e} m, taskilc {ours:.12e} m"
    # and the learning moves it: the third trial is better than the first
    assert in_mujoco[2][0] < 0.6 * in_mujoco[0][0]
