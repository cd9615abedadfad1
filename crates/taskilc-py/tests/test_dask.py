"""taskilc.sweep on a Dask cluster (a real LocalCluster of two worker processes) and on
concurrent.futures executors gives the local sweep's and the command line's results, byte for
byte; a worker killed mid-sweep loses nothing; progress comes as the cases do; an interrupt
keeps what finished; the result shows itself in Jupyter."""

import concurrent.futures
import io
import multiprocessing
import os
import pickle
import signal
import time

import pandas
import pytest

import taskilc

# 16 cases of 10 trials: the unstable gain fails in its cases, the others converge or not
SWEEP = """base = "lissajous"
trials = 10

[grid]
"learning.phi" = [2.0, 4.0, 8.0, 1e6]
"control.zeta1" = [0.8, 1.0, 1.5, 2.0]
"""
CASES = 16
#: the files of `taskilc sweep --out DIR` that SweepCases.write writes too (not the shards')
WRITTEN = {"results.csv", "cases.json", "results.parquet", "map.svg", "map.png"}


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "grid.toml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def expected(cli, sweep_file, tmp_path_factory):
    """What `taskilc sweep FILE --out DIR` wrote, file by file."""
    out = tmp_path_factory.mktemp("cli") / "out"
    cli("sweep", sweep_file, "--quiet", "--out", out)
    written = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith("shard-")}
    assert set(written) == WRITTEN
    return written


@pytest.fixture(scope="module")
def local(sweep_file):
    return taskilc.sweep(str(sweep_file), jobs=2)


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        local_directory=str(tmp_path_factory.mktemp("dask")),
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def same_bytes(result, expected):
    cases = result.cases
    assert cases.complete and len(cases) == CASES and cases.ids() == list(range(CASES))
    assert cases.results_csv().encode() == expected["results.csv"]
    assert cases.results_parquet() == expected["results.parquet"]
    assert cases.cases_json().encode() == expected["cases.json"]


def test_the_local_sweep_writes_the_cli_files(local, expected, tmp_path):
    same_bytes(local, expected)
    table = pandas.read_csv(io.BytesIO(expected["results.csv"]))
    pandas.testing.assert_frame_equal(pandas.DataFrame(local), table)
    folder = local.write(tmp_path / "out")
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == expected
    # written again over its own output; a folder of other files is refused
    local.write(tmp_path / "out")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    with pytest.raises(RuntimeError, match="not an earlier taskilc output"):
        local.write(tmp_path / "mine")
    assert os.listdir(tmp_path / "mine") == ["notes.txt"]


def test_a_dask_sweep_gives_the_same_bytes(client, sweep_file, expected):
    # chunks of 8 run in lockstep packs, of 3 one by one: the same bytes either way
    for chunk_size in (8, 3):
        same_bytes(taskilc.sweep(str(sweep_file), client=client, chunk_size=chunk_size), expected)


def test_a_worker_killed_mid_sweep_loses_nothing(client, sweep_file, expected):
    pids = client.run(os.getpid)
    killed = []

    def kill_one(done, total):
        if killed:
            return
        processing = client.processing()
        busy = [w for w, keys in processing.items() if keys and w in pids]
        if busy:
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed.append((pids[busy[0]], list(processing[busy[0]])))

    result = taskilc.sweep(str(sweep_file), client=client, chunk_size=2, progress=kill_one)
    assert killed, "no worker had a chunk in flight to kill"
    same_bytes(result, expected)
    # the chunks on the worker killed (in flight, or done and lost with its memory) went back
    # to the queue and ran again
    pid, lost = killed[0]

    def runs(key):
        # the scheduler's transitions of the key (its entries start with "scheduler" or not,
        # by version): how often it was given to a worker
        moves = [tuple(s[s.index(key) + 1 : s.index(key) + 3]) for s in client.story(key)
                 if key in s]
        return sum(1 for a, b in moves if b == "processing" and a != "processing")

    assert max(runs(key) for key in lost) >= 2, {key: runs(key) for key in lost}
    # the nanny starts a new worker in its place
    client.wait_for_workers(2, timeout=60)
    assert pid not in client.run(os.getpid).values()


def test_executors_give_the_same_bytes(sweep_file, expected):
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=spawn) as pool:
        same_bytes(taskilc.sweep(str(sweep_file), executor=pool), expected)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        same_bytes(taskilc.sweep(str(sweep_file), executor=pool, chunk_size=4), expected)


SMALL = {"base": "lissajous", "trials": 2, "grid": {"learning.phi": [2.0, 4.0, 6.0, 8.0]}}


def test_progress_counts_up_to_the_total():
    pool = concurrent.futures.ThreadPoolExecutor(2)
    for kwargs in ({"jobs": 1}, {"executor": pool}):
        calls = []
        taskilc.sweep(SMALL, progress=lambda done, total: calls.append((done, total)), **kwargs)
        assert calls and calls[-1] == (4, 4), calls
        assert all(t == 4 for _, t in calls)
        assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    # chunk by chunk: each chunk's cases as it comes
    assert [d for d, _ in calls] == [1, 2, 3, 4]
    pool.shutdown()


def test_a_chunk_that_raises_is_raised_as_itself_the_rest_cancelled():
    # a worker that cannot run its chunk (here: a payload it refuses) fails the sweep with
    # that error, not a half table
    class Broken(concurrent.futures.ThreadPoolExecutor):
        def submit(self, fn, payload, ids, jobs):
            if ids[0] == 2:
                return super().submit(fn, payload.replace('"taskilc":', '"taskilc_other":'), ids, jobs)
            return super().submit(fn, payload, ids, jobs)

    with Broken(2) as pool, pytest.raises(ValueError, match="this worker has taskilc"):
        taskilc.sweep(SMALL, executor=pool, chunk_size=1)


def test_an_interrupted_sweep_keeps_what_finished():
    # six chunks of eight cases on one thread (about 2 s in all): the interrupt comes once
    # the first cases are back, in the first or second chunk
    spec = {"base": "lissajous", "trials": 20,
            "grid": {"learning.phi": [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
                     "control.zeta1": [1.0, 1.25, 1.5, 1.75, 2.0, 2.5]}}

    def press_interrupt(done, total):
        if done:
            import _thread

            _thread.interrupt_main()  # as the kernel's interrupt button does

    started = time.monotonic()
    with pytest.raises(taskilc.Interrupted, match=r"interrupted after \d+ of 48 cases") as e:
        taskilc.sweep(spec, jobs=1, progress=press_interrupt)
    assert isinstance(e.value, KeyboardInterrupt)
    partial = e.value.result
    assert isinstance(partial, taskilc.SweepResult)
    assert 0 < len(partial.cases) < 48 and not partial.cases.complete
    assert sorted(set(partial["case"])) == partial.cases.ids()
    assert "interrupted" in repr(partial).splitlines()[0]
    assert time.monotonic() - started < 30

    # on an executor: the chunks waiting are cancelled, those back are kept
    def stop(done, total):
        raise KeyboardInterrupt

    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        with pytest.raises(taskilc.Interrupted, match="interrupted after 1 of 48") as e:
            taskilc.sweep(spec, executor=pool, chunk_size=1, progress=stop)
    assert e.value.result.cases.ids() == [0]


def test_refusals():
    with pytest.raises(taskilc.ExperimentError, match="client.*not both"):
        taskilc.sweep(SMALL, client=object(), executor=object())
    with pytest.raises(taskilc.ExperimentError, match="chunk_size = 0"):
        taskilc.sweep(SMALL, executor=object(), chunk_size=0)
    with pytest.raises(taskilc.ExperimentError, match="jobs = 0"):
        taskilc.sweep(SMALL, executor=object(), jobs=0)
    payload = taskilc._native._sweep_payload(SMALL)
    with pytest.raises(ValueError, match="case 4 is not a case of this sweep"):
        taskilc._native._sweep_chunk(payload, [4])
    line = taskilc._native._sweep_chunk(payload, [1])
    with pytest.raises(ValueError, match="case 1 came back twice"):
        taskilc._native._sweep_cases(payload, line + line, False)
    with pytest.raises(ValueError, match=r"3 of 4 cases missing \(cases 0, 2, 3\)"):
        taskilc._native._sweep_cases(payload, line)


def test_a_worker_whose_files_differ_refuses_the_chunk(tmp_path):
    (tmp_path / "base.toml").write_text(taskilc.Experiment.preset("lissajous").to_toml())
    (tmp_path / "sweep.toml").write_text('base = "base.toml"\n[grid]\n"learning.phi" = [4.0]\n')
    payload = taskilc._native._sweep_payload(str(tmp_path / "sweep.toml"))
    with open(tmp_path / "base.toml", "a") as f:
        f.write("\n# edited on this worker\n")
    # a process keeps the sweep it last saw: another one's payload stands for a worker new
    # to this sweep
    taskilc._native._sweep_payload(SMALL)
    with pytest.raises(ValueError, match="base.toml differs here .* the same files"):
        taskilc._native._sweep_chunk(payload, [0])


def test_the_result_shows_itself(local, expected, tmp_path):
    counts = local.cases.counts()
    assert counts["cases"] == counts["done"] == CASES and counts["failed"] > 0
    html = local._repr_html_()
    assert f"{CASES} cases, {counts['converged']} converged" in html
    assert "<svg" in html and "<table" in html
    first = repr(local).splitlines()[0]
    assert first.startswith("<taskilc.SweepResult sweep ") and "failed or refused" in first
    assert repr(local.cases).startswith("<taskilc.SweepCases")
    # a selection is a plain table; a pickle keeps the cases
    assert type(local[local["status"] == "ok"]) is pandas.DataFrame
    back = pickle.loads(pickle.dumps(local))
    pandas.testing.assert_frame_equal(back, local)
    assert back.cases.results_csv() == local.cases.results_csv()
    # the map, as `taskilc sweep` draws it
    assert local.cases.figure_names() == ["map"]
    figure = local.figure()
    assert figure._repr_svg_().encode() == expected["map.svg"]
    figure.save(tmp_path / "map.png")
    assert (tmp_path / "map.png").read_bytes() == expected["map.png"]
    with pytest.raises(ValueError, match='figure "band": .* has map'):
        local.figure("band")
