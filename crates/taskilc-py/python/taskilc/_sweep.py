"""`taskilc.sweep`: a sweep's cases on this machine's cores, on a Dask cluster or on any
concurrent.futures.Executor (a process pool, Ray's), with the same results, byte for byte, as
the command line's `taskilc sweep`; progress as the cases come back, and an interrupt that
keeps what finished.

The cases go out in chunks of case numbers; each chunk is run by `_run_chunk` on a worker (which
rebuilds the sweep from its payload: the sweep text, its name and the folder of its base, so the
workers need the same files) and comes back as JSON lines, exact to the last bit. A chunk lost
with its worker is run again by the scheduler (Dask's own retries); the lines are kept by case,
so nothing is counted twice, and a case missing at the end is refused.
"""

from __future__ import annotations

import hashlib
import html
import io
import json
import math
import operator
import os
import uuid
from typing import Any, Dict, List, Optional, Sequence

from . import _native, _progress

#: the lockstep lanes: cases integrated together, four at a time (the same bytes either way)
LANES = 4
#: most cases a default chunk holds
MAX_CHUNK = 64


def _run_chunk(payload: str, ids: Sequence[int], jobs: int = 1) -> List[str]:
    """Runs the cases `ids` of the payload's sweep on `jobs` threads of this process; their
    JSON lines. What a worker runs (a module-level function, so it pickles by name)."""
    from taskilc import _native as native  # the worker's own taskilc

    return native._sweep_chunk(payload, list(ids), jobs)


def _refuse(path: str, value: Any, reason: str) -> Exception:
    err = _native.ExperimentError(f"taskilc.sweep: {path} = {value}: {reason}")
    err.file, err.path, err.value, err.reason, err.line = (
        "taskilc.sweep", path, str(value), reason, None,
    )
    return err


def _workers(client: Any, executor: Any) -> int:
    """How many chunks run at once: the cluster's threads, the executor's workers."""
    try:
        if client is not None:
            info = client.scheduler_info()["workers"]
            return max(1, sum(int(w.get("nthreads", 1)) for w in info.values()))
        return max(1, int(getattr(executor, "_max_workers", 0) or os.cpu_count() or 1))
    except Exception:
        return os.cpu_count() or 1


def default_chunk(cases: int, workers: int) -> int:
    """Cases per chunk: about eight chunks per worker (for progress and for balance when a
    worker is slow or lost), at most MAX_CHUNK, and a multiple of the lockstep LANES once
    there are that many."""
    size = max(1, math.ceil(cases / (8 * max(1, workers))))
    if size >= LANES:
        size = LANES * math.ceil(size / LANES)
    return min(size, MAX_CHUNK)


def sweep(
    sweep: Any,
    jobs: Optional[int] = None,
    *,
    client: Any = None,
    executor: Any = None,
    chunk_size: Optional[int] = None,
    progress: Any = None,
) -> Any:
    """Runs every case of a sweep, given as a sweep file's path or a dict shaped as the file
    is ({"base": "lissajous", "trials": 10, "grid": {"learning.phi": [1, 2, 4]}}).

    Without `client` or `executor` the cases run on `jobs` threads of this process (default:
    every core). With `client` (a dask.distributed.Client) or `executor` (any
    concurrent.futures.Executor: a ProcessPoolExecutor, Ray's) they go out in chunks of
    `chunk_size` cases (default: about eight chunks per worker; locally, where cases are
    taken four at a time by each thread, it is not used), each run on `jobs` threads of its
    worker (default 1); the workers need the sweep's files at the same paths (the sweep and
    its base file are compared, the files they name are not). A chunk lost with its Dask
    worker is run again by Dask; an executor's failure (a process pool's BrokenProcessPool,
    an exception in a chunk) is raised as itself, the chunks still waiting cancelled.

    Returns a SweepResult: the results table (a pandas DataFrame, the rows of
    `taskilc sweep`'s results.csv, the same bytes wherever the cases ran) with the cases
    behind it (`.cases`, `.write(folder)`, `.figure(stem)`). A case refused or failed is a
    row with its message; the sweep goes on. `progress`: None (a bar in an interactive
    session), True, False, or a callable f(done, total). Interrupted (the kernel's interrupt
    button, Ctrl-C), it raises taskilc.Interrupted whose `.result` is the SweepResult of the
    cases done."""
    if client is not None and executor is not None:
        raise _refuse("client", "given with executor", "give client (Dask) or executor, not both")
    if chunk_size is not None:
        try:
            if isinstance(chunk_size, bool):
                raise TypeError
            chunk_size = operator.index(chunk_size)
        except TypeError:
            raise _refuse("chunk_size", chunk_size, "must be a whole number of at least 1") from None
        if chunk_size < 1:
            raise _refuse("chunk_size", chunk_size, "must be a whole number of at least 1")
    result = _result_class()  # pandas missing: said before anything runs
    payload = _native._sweep_payload(sweep, jobs)
    info = json.loads(payload)
    total = int(info["cases"])
    bar = _progress.bar(total, f"sweep {info['name']}", "case", progress)
    try:
        if client is None and executor is None:
            try:
                cases = _native._sweep_local(payload, jobs, bar)
            except _progress.Interrupted as e:
                raise _progress.Interrupted(str(e), result._of(e.result)) from None
        else:
            size = chunk_size or default_chunk(total, _workers(client, executor))
            cases = _distributed(payload, total, jobs or 1, size, client, executor, bar)
    finally:
        bar.close()
    return result._of(cases)


def _distributed(
    payload: str, total: int, jobs: int, size: int, client: Any, executor: Any, bar: Any
) -> Any:
    """The chunks on a Dask cluster or an executor, consumed as they complete."""
    chunks = [list(range(i, min(i + size, total))) for i in range(0, total, size)]
    lines: Dict[int, str] = {}
    futures: List[Any] = []

    def cancel() -> None:
        if client is not None:
            client.cancel(futures)
        else:
            for f in futures:
                f.cancel()

    def interrupted() -> BaseException:
        cancel()
        done = _native._sweep_cases(payload, list(lines.values()), False)
        return _progress.Interrupted(
            f"interrupted after {len(done)} of {total} cases: the cases done are this "
            "exception's `result` (in a notebook: sys.last_value.result)",
            _result_class()._of(done),
        )

    try:
        if client is not None:
            from distributed import as_completed

            # a key per sweep call and chunk, named for the dashboard: a chunk recomputed (its
            # worker lost) is the same task; a call after an interrupted one does not meet the
            # keys still being cancelled
            call = hashlib.sha1(f"{payload}\0{jobs}\0{uuid.uuid4()}".encode()).hexdigest()[:16]
            for ids in chunks:
                futures.append(client.submit(
                    _run_chunk, payload, ids, jobs,
                    key=f"taskilc-sweep-{call}-{ids[0]}-{len(ids)}",
                ))
            wanted = dict(zip((f.key for f in futures), chunks))
            waiting = as_completed(futures)
        else:
            from concurrent.futures import as_completed as cf_completed

            futures.extend(executor.submit(_run_chunk, payload, ids, jobs) for ids in chunks)
            wanted = dict(zip(map(id, futures), chunks))
            waiting = cf_completed(futures)
    except KeyboardInterrupt:
        raise interrupted() from None
    except BaseException:
        cancel()
        raise

    try:
        for future in waiting:
            got = future.result()
            ids = wanted[future.key if client is not None else id(future)]
            if len(got) != len(ids):
                raise RuntimeError(
                    f"taskilc.sweep: a chunk of {len(ids)} cases from {ids[0]} came back with "
                    f"{len(got)}"
                )
            for case, line in zip(ids, got):
                lines[case] = line
            bar.update(len(lines))
    except KeyboardInterrupt:
        raise interrupted() from None
    except BaseException:
        cancel()
        raise
    return _native._sweep_cases(payload, [lines[k] for k in sorted(lines)], True)


def _figure(cases: Any, stem: str) -> Any:
    from ._figure import Figure, write_atomically

    def png(path: str) -> None:
        write_atomically(path, cases.figure_png(stem))

    return Figure(stem, cases.figure_svg(stem), png)


def _define() -> Any:
    import pandas

    class SweepResult(pandas.DataFrame):
        """A sweep's results table (a pandas DataFrame: the rows of `taskilc sweep`'s
        results.csv) with the cases behind it: `.cases` (their counts, the CSV, Parquet and
        cases.json bytes), `.write(folder)` (the command line's files and figures),
        `.figure(stem)`. Tables derived from it (a selection, a groupby) are plain
        DataFrames."""

        _metadata = ["cases"]

        @property
        def _constructor(self) -> Any:
            return pandas.DataFrame

        @classmethod
        def _of(cls, cases: Any) -> "SweepResult":
            table = pandas.read_csv(io.StringIO(cases.results_csv()))
            out = cls(table)
            out.cases = cases
            return out

        def write(self, folder: Any) -> Any:
            """Writes results.csv, cases.json, results.parquet and the figures into `folder`
            (the bytes of `taskilc sweep --out folder`); returns its path."""
            return self.cases.write(folder)

        def figure(self, stem: Optional[str] = None) -> Any:
            """Figure `stem` ("map", "axis", "band", "histogram", as the sweep's shape allows;
            default: the map, else the first), drawn as `taskilc sweep` draws it."""
            if stem is None:
                names = self.cases.figure_names()
                if not names:
                    raise ValueError(f"{self.cases.name}: no figures (its shape allows none)")
                stem = "map" if "map" in names else names[0]
            return _figure(self.cases, stem)

        def _header(self) -> str:
            c = self.cases.counts()
            done = (
                f"{c['done']} cases" if c["done"] == c["cases"]
                else f"{c['done']} of {c['cases']} cases (interrupted)"
            )
            return (
                f"sweep {self.cases.name}: {done}, {c['converged']} converged, "
                f"{c['failed'] + c['invalid']} failed or refused"
            )

        def __repr__(self) -> str:
            if getattr(self, "cases", None) is None:
                return pandas.DataFrame.__repr__(self)
            return f"<taskilc.SweepResult {self._header()}>\n{pandas.DataFrame.__repr__(self)}"

        def _repr_html_(self) -> Optional[str]:
            table = pandas.DataFrame._repr_html_(self)
            if getattr(self, "cases", None) is None:
                return table
            parts = [f"<p><b>{html.escape(self._header(), quote=True)}</b></p>"]
            try:
                names = self.cases.figure_names()
            except Exception:  # a figure that cannot be drawn leaves the table
                names = []
            if names:
                stem = "map" if "map" in names else names[0]
                parts.append(
                    f'<div style="max-width: 720px">{self.cases.figure_svg(stem)}</div>'
                )
            parts.append(table or "")
            return "\n".join(parts)

    # taskilc.SweepResult by name: pickles find it there
    SweepResult.__module__, SweepResult.__qualname__ = "taskilc", "SweepResult"
    return SweepResult


_defined: Optional[Any] = None


def _result_class() -> Any:
    """SweepResult, defined on first use: pandas is imported only when a sweep needs it."""
    global _defined
    if _defined is None:
        try:
            _defined = _define()
        except ImportError:
            raise ImportError(
                "taskilc.sweep needs pandas: pip install pandas (or pip install 'taskilc[pandas]')"
            ) from None
    return _defined


def __getattr__(name: str) -> Any:
    if name == "SweepResult":
        return _result_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
