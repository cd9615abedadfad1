"""The paper's Fig. 3 from Python: the endpoint paths of trials 1, 3 and 10 of D-type
learning on the planar four-joint arm, against the desired Lissajous figure, with the arm
drawn at its initial posture.

    python examples/python/fig3_lissajous.py [OUT.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files, no window
import matplotlib.pyplot as plt
import numpy as np

import taskilc


def arm_points(robot_lengths, q):
    """Joint positions of a planar arm with relative joint angles q (rad)."""
    angles = np.cumsum(q)
    xs = np.concatenate([[0.0], np.cumsum(robot_lengths * np.cos(angles))])
    ys = np.concatenate([[0.0], np.cumsum(robot_lengths * np.sin(angles))])
    return xs, ys


def main(out="fig3-lissajous.png"):
    exp = taskilc.Experiment.preset("lissajous")
    result = exp.run()
    lengths = np.array(exp.to_dict()["robot"]["lengths_m"])

    fig, ax = plt.subplots(figsize=(8, 6))
    first = result.trials[0]
    ax.plot(first.x_d[:, 0], first.x_d[:, 1], "k--", lw=1, label="desired $x_d$")
    for n, style in [(1, "tab:red"), (3, "tab:orange"), (10, "tab:blue")]:
        trial = result.trial(n)
        ax.plot(trial.x[:, 0], trial.x[:, 1], color=style, lw=1.2,
                label=f"trial {n}: rms {trial.metrics['rms_error_m'] * 1e3:.2f} mm")
    xs, ys = arm_points(lengths, first.q[0])
    ax.plot(xs, ys, "o-", color="0.4", lw=2, ms=4, label="arm at t = 0")
    # the arm's endpoint is the tool position the library computes
    tip = exp.robot.tool_position(first.q[0])
    assert np.allclose([xs[-1], ys[-1]], tip, atol=1e-12)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Fig. 3: D-type learning of the Lissajous figure")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}: rms error {result.metrics[0]['rms_error_m']:.3e} m at trial 1, "
          f"{result.metrics[-1]['rms_error_m']:.3e} m at trial 10")


if __name__ == "__main__":
    main(*sys.argv[1:])
