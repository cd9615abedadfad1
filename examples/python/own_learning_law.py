"""A learning law written in Python, stepped through taskilc's learner and compared with the
paper's eq. 3 on the same arm and path.

The learner runs a trial with the current feedforward v_n and applies the experiment's law
(eq. 3, D-type: v_{n+1} = v_n - Phi dxdot_n); setting `learner.feedforward` afterwards
replaces what it learned. Here a PD-type law, v_{n+1} = v_n - Phi dxdot_n - Gamma dx_n,
takes its place.

    python examples/python/own_learning_law.py [OUT.png [TRIALS]]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import taskilc

PHI = 8.0     # N s/m, the experiment's own learning gain
GAMMA = 10.0  # N/m, the position term this law adds


def pd_type(trial):
    return trial.v - PHI * trial.dxdot - GAMMA * trial.dx


def main(out="own-learning-law.png", trials=10):
    exp = taskilc.Experiment.preset("lissajous")
    eq3 = [m["rms_error_m"] for m in exp.run(trials=trials).metrics]

    learner = exp.learner()
    mine = []
    for _ in range(trials):
        trial = learner.run_trial()
        mine.append(trial.metrics["rms_error_m"])
        learner.feedforward = pd_type(trial)

    print("trial   eq. 3 (m)     PD-type (m)")
    for n, (a, b) in enumerate(zip(eq3, mine), start=1):
        print(f"{n:5}   {a:.4e}    {b:.4e}")

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.semilogy(range(1, trials + 1), eq3, "o-", label="eq. 3, D-type (built in)")
    ax.semilogy(range(1, trials + 1), mine, "s-", label=f"PD-type from Python, Γ = {GAMMA:g} N/m")
    ax.set_xlabel("trial")
    ax.set_ylabel("rms endpoint error (m)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return eq3, mine


if __name__ == "__main__":
    args = sys.argv[1:]
    main(*args[:1], *map(int, args[1:2]))
