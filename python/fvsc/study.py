"""Studies: parameter sweeps and Monte Carlo robustness (``fvsc_sim::study``), run in Rust on
every core, or split over a Dask cluster.

>>> from fvsc.study import Study
>>> s = Study(factors=[{"path": "plant.payload.mass", "uniform": [0.0, 5.0]}], runs=20, seed=1,
...           cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])
>>> df = s.run()                       # Rust threads, no GIL   # doctest: +SKIP
>>> df = s.run(executor=client)        # a dask.distributed.Client   # doctest: +SKIP
>>> with local_cluster(workers=2) as cluster:   # processes on 127.0.0.1   # doctest: +SKIP
...     df = s.run(executor=distributed.Client(cluster.address))

Run ``i``'s sampled values and noise seed depend on (``seed``, its point) only, so any split of
the runs gives the same rows (tested: 1, 2 and 7 threads, and a Dask cluster).
"""
from __future__ import annotations

import contextlib
import copy
import os
import numbers
import signal
import socket
import subprocess
import sys
import time
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

from . import _fvsc
from ._util import atomic_write, check_output

__all__ = ["Study", "run_chunk", "local_cluster", "ProcessCluster"]

#: Runs per Dask task.
CHUNK = 200


class ProcessCluster:
    """A Dask cluster of separate processes (:func:`local_cluster`): ``address`` is the
    scheduler's (``tcp://127.0.0.1:PORT``), ``processes`` the scheduler's then each worker's
    ``subprocess.Popen``. Pickles as its address: the copy owns no processes."""

    def __init__(self, address: str, processes: Sequence["subprocess.Popen[bytes]"] = ()) -> None:
        self.address, self.processes = address, list(processes)

    def __reduce__(self) -> Any:
        return (ProcessCluster, (self.address,))

    def __repr__(self) -> str:
        return f"ProcessCluster({self.address}, {len(self.processes) - 1} workers)"


@contextlib.contextmanager
def local_cluster(workers: int = 2, *, threads: int = 1, stop_timeout: float = 20.0) -> Iterator[ProcessCluster]:
    """A Dask cluster on this machine made as one of many machines is: ``dask scheduler`` on
    127.0.0.1 and ``workers`` ``dask worker --nthreads threads`` processes (the ``dask``
    command installed beside this Python, ``pip install fvsc[study]``), each in a process
    session of its own, with no dashboards. Yields a :class:`ProcessCluster` as soon as the
    processes are started (connect with ``distributed.Client(cluster.address)`` and
    ``client.wait_for_workers(workers)``). On exit, also on an error or Ctrl-C, every process and
    its children get SIGTERM, then SIGKILL after ``stop_timeout`` seconds."""
    from . import ArgumentError

    for name, value in (("workers", workers), ("threads", threads)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 1 <= value <= 256:
            raise ArgumentError(f"{name} must be an integer in 1..256, got {value!r}")
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    if not os.path.exists(dask):
        raise ArgumentError(f"no dask command beside {sys.executable} (pip install fvsc[study])")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"

    def start(args: List[str]) -> "subprocess.Popen[bytes]":
        return subprocess.Popen([dask, *args, "--no-dashboard"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)

    procs = [start(["scheduler", "--host", "127.0.0.1", "--port", str(port)])]
    try:
        for _ in range(int(workers)):
            procs.append(start(["worker", address, "--nthreads", str(int(threads)), "--host", "127.0.0.1"]))
        yield ProcessCluster(address, procs)
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        deadline = time.monotonic() + stop_timeout
        for p in procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)


def run_chunk(spec: Dict[str, Any], indices: Sequence[int]) -> List[Dict[str, Any]]:
    """The rows of runs ``indices`` of the canonical study ``spec`` (``Study.spec``; what a Dask
    task runs)."""
    if isinstance(indices, (str, bytes)) or not all(
            isinstance(i, numbers.Integral) and not isinstance(i, bool) and 0 <= i < 2**63 for i in indices):
        from . import ArgumentError

        raise ArgumentError(f"indices must be run indices (integers >= 0), got {list(indices)[:5]!r}")
    return _fvsc._study_run(spec, [int(i) for i in indices])


class Study:
    """A study: a base scenario (``None``: the built-in paper scenario; a path to a scenario
    TOML file), ``factors`` (dicts ``{"path": ..., "values": [...] | "uniform": [lo, hi] |
    "normal": [mean, std] | "log_uniform": [lo, hi]}`` over any field path of the scenario),
    ``runs`` samples per grid point, the root ``seed``, ``sampling`` (``"random"`` or ``"lhs"``),
    and the ``controllers`` and ``cases`` to run (default: all); ``trace_every=n`` keeps every
    n-th control instant of each run in its row (``rows()[i]["trace"]``: the trace's flat
    tables). Rust checks everything on construction (errors name the field path) — before any
    run or task. A factor's values are in its field's unit (``plant.payload.mass`` in kg,
    ``plant.mass_scale`` and ``plant.friction_scale`` as factors of the nominal, gains as in
    ``fvsc.control``)."""

    def __init__(self, scenario: Optional[str] = None, factors: Sequence[Dict[str, Any]] = (), *,
                 runs: int = 1, seed: int = 0, sampling: str = "random",
                 controllers: Sequence[str] = (), cases: Sequence[str] = (),
                 trace_every: Optional[int] = None) -> None:
        study: Dict[str, Any] = {"runs": runs, "seed": seed, "sampling": sampling, "factors": list(factors),
                                 "controllers": list(controllers), "cases": list(cases)}
        if trace_every is not None:
            study["trace_every"] = trace_every
        text = None
        if scenario is None:
            study["base"] = "paper"
        else:
            from ._util import read_text

            text = read_text(scenario, "scenario")
        self._spec = _fvsc._study_spec(study, text, None if scenario is None else os.fspath(scenario))
        self._size: Optional[Tuple[int, int]] = None

    @classmethod
    def from_file(cls, path: str) -> "Study":
        """A study file (``fvsc study FILE``'s format, read by the same Rust code)."""
        return _restore(_fvsc._study_file(str(path)))

    @property
    def spec(self) -> Dict[str, Any]:
        """The canonical specification (base scenario inlined; a copy)."""
        return copy.deepcopy(self._spec)

    @property
    def size(self) -> "tuple[int, int]":
        """``(points, runs)``."""
        if self._size is None:
            self._size = tuple(_fvsc._study_size(self._spec))  # type: ignore[assignment]
        return self._size  # type: ignore[return-value]

    def __reduce__(self) -> Any:
        return (_restore, (self._spec,))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Study) and other._spec == self._spec

    def __repr__(self) -> str:
        points, runs = self.size
        return f"Study({points} points, {runs} runs)"

    def rows(self, executor: Any = None, chunk: int = CHUNK, progress: bool = False) -> List[Dict[str, Any]]:
        """Every run's row (dicts, in run order): in Rust threads without the GIL when
        ``executor`` is ``None``; with a ``dask.distributed.Client``, tasks of ``chunk`` runs
        each, executed in Rust on the workers and gathered in run order. ``progress``: report
        the runs done, their rate and the time left (tqdm where installed, else a line on
        stderr every two seconds)."""
        from ._progress import Progress

        _, total = self.size
        with Progress(total, "runs", progress) as bar:
            if executor is None:
                return _fvsc._study_run(self._spec, None, bar.update_to if progress else None)
            chunks = [list(range(a, min(a + chunk, total))) for a in range(0, total, chunk)]
            # One future for the whole spec (a dict passed alone would scatter per key).
            [spec] = executor.scatter([self._spec], broadcast=True, hash=False)
            futures = executor.map(run_chunk, [spec] * len(chunks), chunks, pure=False)
            if progress:
                from distributed import as_completed  # type: ignore[import-untyped]

                size = {f.key: len(c) for f, c in zip(futures, chunks)}
                done = 0
                for f in as_completed(futures):
                    done += size[f.key]
                    bar.update_to(done)
            out: List[Dict[str, Any]] = []
            for part in executor.gather(futures):
                out.extend(part)
            return out

    def run(self, executor: Any = None, chunk: int = CHUNK, progress: bool = False) -> Any:
        """The rows as a pandas DataFrame: ``run, point, case, controller``, one column per factor
        path, ``seed_offset``, ``<metric>_<joint>`` (joints from 0; floats, NaN where a metric
        does not apply or the run failed) and ``error`` (``None`` when the run succeeded).
        ``progress`` as in :meth:`rows`."""
        return self.frame(self.rows(executor, chunk, progress))

    def frame(self, rows: List[Dict[str, Any]]) -> Any:
        """``rows`` as the DataFrame of :meth:`run`."""
        import pandas as pd  # type: ignore[import-untyped]

        if not rows:
            return pd.DataFrame()
        # The Rust table's layout (fvsc_sim::study::layout), for the widest row: each column's
        # name and where a row holds its value.
        dof = max(len(r["metrics"]) for r in rows)
        data: Dict[str, List[Any]] = {}
        metrics = []
        for name, kind, key, index in _fvsc._study_layout(self._spec, dof):
            if kind == "factor":
                data[name] = [r["values"][index] for r in rows]
            elif kind == "metric":
                data[name] = [r["metrics"][index].get(key) if index < len(r["metrics"]) else None for r in rows]
                metrics.append(name)
            else:
                data[name] = [r[key] for r in rows]
        df = pd.DataFrame(data)
        df[metrics] = df[metrics].astype(float)  # a metric that does not apply is NaN
        return df

    def to_parquet(self, path: str, frame: Any = None, executor: Any = None) -> Any:
        """Writes the study's DataFrame (``frame``, or a fresh run) to Parquet (pyarrow), with
        the canonical specification in the file's metadata (``fvsc.study``); returns the frame."""
        import pyarrow as pa  # type: ignore[import-untyped]
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        out = check_output(path, ["parquet"])  # before the runs, not after
        df = self.run(executor) if frame is None else frame
        table = pa.Table.from_pandas(df, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"fvsc.study"] = _fvsc._study_json(self._spec).encode()
        atomic_write(out, lambda tmp: pq.write_table(table.replace_schema_metadata(meta), tmp))
        return df

    def plot(self, frame: Any, metric: str = "rms_error_1", factor: Optional[str] = None) -> Any:
        """Box plots of ``metric`` (a column of :meth:`run`'s frame: ``<metric>_<joint>``, joints
        from 0) per controller and, with ``factor``, a metric-vs-factor scatter (matplotlib);
        axes labelled with the metric, its joint and its unit. Returns the figure."""
        import matplotlib.pyplot as plt

        from . import ArgumentError

        if metric not in frame.columns:
            metrics = sorted(c for c in frame.columns if c.rsplit("_", 1)[-1].isdigit())
            raise ArgumentError(f"metric {metric!r} is not a column of the frame (they are {', '.join(metrics)})")
        if factor is not None and factor not in frame.columns:
            raise ArgumentError(f"factor {factor!r} is not a column of the frame")
        ok = frame[frame["error"].isna()]
        names = list(dict.fromkeys(ok["controller"]))
        name, _, joint = metric.rpartition("_")
        unit = _fvsc.METRIC_UNITS.get(name) if joint.isdigit() else None
        label = f"{name.replace('_', ' ')}, joint {joint} (0-based) ({unit})" if unit else metric
        n = 2 if factor else 1
        fig, axes = plt.subplots(1, n, figsize=(6 * n, 4.2), squeeze=False)
        ax = axes[0][0]
        ax.boxplot([ok[ok["controller"] == c][metric] for c in names])
        ax.set_xticks(range(1, len(names) + 1), names, rotation=20, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.set_title(f"over {ok['point'].nunique()} points", fontsize=10)
        if factor:
            ax = axes[0][1]
            for c in names:
                sub = ok[ok["controller"] == c]
                ax.scatter(sub[factor], sub[metric], s=10, label=c)
            ax.set_xlabel(_factor_label(factor))
            ax.set_ylabel(label)
            ax.legend(fontsize=7, loc="best", framealpha=0.8)
        fig.tight_layout()
        return fig


#: The units of the plant factors' paths (axis labels).
_FACTOR_UNITS = {"plant.payload.mass": "kg", "plant.mass_scale": "× nominal", "plant.friction_scale": "× nominal",
                 "plant.armature_scale": "× nominal"}


def _factor_label(path: str) -> str:
    unit = _FACTOR_UNITS.get(path)
    return f"{path} ({unit})" if unit else path


def _restore(spec: Dict[str, Any]) -> Study:
    s = Study.__new__(Study)
    s._spec = spec
    s._size = None
    return s
