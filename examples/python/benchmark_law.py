"""Your own learning law, ranked in the open benchmark beside the built-in ones.

Steepest descent with an exact line search on the trial's lifted model: the gradient
d = G^T e of ||e||^2 / 2, and the step beta that minimises ||e - beta G d||^2 on the model.

    python examples/python/benchmark_law.py [OUT_DIR]
"""

import sys

import numpy as np

import taskilc


def steepest(e, v, context):
    d = context.apply_GT(e)  # the adjoint pass: G^T e
    gd = context.apply_G(d)  # the forward pass: G d
    beta = np.sum(d * d) / max(np.sum(gd * gd), 1e-300)
    return v - beta * d


def main(out=None, tasks=("lissajous", "pen-circle"), worlds=("ideal", "noise"), trials=30):
    board = taskilc.benchmark(steepest, tasks=list(tasks), worlds=list(worlds), trials=trials, out=out)
    print(board[["task", "world", "law", "place", "trials_to_tenfold", "rms_at_30_m"]].to_string(index=False))
    return board


if __name__ == "__main__":
    main(*sys.argv[1:2])
