"""A Monte Carlo study on a Dask cluster: a scheduler and two single-threaded workers started
here with the ``dask`` command line on 127.0.0.1 (what a cluster of many machines looks like,
on one), 128 runs of PD and the paper's PD + fuzzy VSC with an unknown payload (0-5 kg) and
friction (scale 1 +- 0.1), sent as tasks of 16 runs, each run in Rust on a worker. The rows
gathered from the cluster equal the rows of the same study run on this machine's cores, bit
for bit. The cluster is torn down when the script ends, also on an error
(dask_study.png: the RMS error of joint 1, from 0, against the payload).

    python examples/python/dask_study.py [OUT_DIR]

Needs the study extra: ``pip install fvsc[study]`` (Dask, pandas, pyarrow).
"""
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import matplotlib
from distributed import Client

from fvsc.study import Study

matplotlib.use("Agg")

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
DASK = os.path.join(os.path.dirname(sys.executable), "dask")   # the dask command of this Python


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(args):
    # a session of its own, so that tearing down reaches the worker's child processes too
    return subprocess.Popen([DASK, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    deadline = time.monotonic() + 20
    for p in procs:
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=10)


study = Study(None, [{"path": "plant.payload.mass", "uniform": [0.0, 5.0]},
                     {"path": "plant.friction_scale", "normal": [1.0, 0.1]}],
              runs=64, seed=7, sampling="lhs", cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])
port = free_port()
address = f"tcp://127.0.0.1:{port}"
procs = [start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])]
try:
    procs += [start(["worker", address, "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"])
              for _ in range(2)]
    with Client(address, timeout=60) as client:
        client.wait_for_workers(2, timeout=120)
        t0 = time.perf_counter()
        on_cluster = study.run(executor=client, chunk=16)
        elapsed = time.perf_counter() - t0
finally:
    stop(procs)

print(f"{len(on_cluster)} runs on 2 Dask workers in {elapsed:.2f} s")
local = study.run()                                  # the same study on this machine's cores
assert on_cluster.equals(local), "the cluster's rows differ from the local rows"
print("the cluster's rows equal the local rows, bit for bit")
assert on_cluster["error"].isna().all(), on_cluster["error"].dropna()
summary = on_cluster.groupby("controller")["rms_error_1"].agg(["mean", "std", "max"])
print("RMS error of joint 1 (rad) over the payload and friction draws:")
print(summary.to_string(float_format=lambda v: f"{v:.5f}"))
fig = study.plot(on_cluster, metric="rms_error_1", factor="plant.payload.mass")
fig.savefig(OUT / "dask_study.png", dpi=120)
