"""What a run costs from Python, against the library call it wraps.

Times Experiment.run on the built-in Lissajous experiment (10 trials), keeping every record and
none, and prints the minimum and median wall time of each with the compute time the core
measured inside the same runs (Result.compute_s: the learner and the trials). Compare the
medians with criterion's `stream_trials` bench, run in the same sitting:

    cargo bench -p taskilc-output --bench stream
    python crates/taskilc-py/bench/run_overhead.py [RUNS]

It also runs two experiments on two threads at once, to show that the interpreter lock is
released during a run (on two cores, two runs take about as long as one).
"""

import statistics
import sys
import threading
import time

import taskilc


def timed(fn, runs):
    walls, inner = [], []
    for _ in range(runs):
        start = time.perf_counter()
        result = fn()
        walls.append(time.perf_counter() - start)
        inner.append(result.compute_s)
    return walls, inner


def main(runs=60):
    exp = taskilc.Experiment.preset("lissajous")
    exp.run()  # warm up: caches, page faults
    print(f"taskilc {taskilc.__version__}, {runs} runs of the 10-trial Lissajous experiment")
    print("records   wall min (ms)   wall median (ms)   core's compute_s median (ms)")
    for records in ["all", "none"]:
        walls, inner = timed(lambda: exp.run(records=records), runs)
        print(
            f"{records:7}   {min(walls) * 1e3:13.2f}   {statistics.median(walls) * 1e3:16.2f}"
            f"   {statistics.median(inner) * 1e3:28.2f}"
        )

    one = statistics.median(timed(lambda: exp.run(records="none"), runs // 3)[0])
    pair = []
    for _ in range(runs // 3):
        threads = [threading.Thread(target=exp.run, kwargs={"records": "none"}) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        pair.append(time.perf_counter() - start)
    print(
        f"two runs on two threads: {statistics.median(pair) * 1e3:.2f} ms median, "
        f"one run {one * 1e3:.2f} ms ({statistics.median(pair) / one:.2f}x one run)"
    )


if __name__ == "__main__":
    main(*map(int, sys.argv[1:]))
