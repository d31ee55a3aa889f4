"""A Monte Carlo study on a Dask cluster: a scheduler and two single-threaded workers started
here as processes of the ``dask`` command line on 127.0.0.1 (``fvsc.study.local_cluster``:
what a cluster of many machines looks like, on one), 128 runs of PD and the paper's PD +
fuzzy VSC with an unknown payload (0-5 kg) and friction (scale 1 +- 0.1), sent as tasks of 16
runs, each run in Rust on a worker. The rows gathered from the cluster equal the rows of the
same study run on this machine's cores, bit for bit. The cluster is torn down when the script
ends, also on an error (dask_study.png: the RMS error of joint 1, from 0, against the payload).

    python examples/python/dask_study.py [OUT_DIR]

Needs the study extra: ``pip install fvsc[study]`` (Dask, pandas, pyarrow).
"""
import pathlib
import sys
import time

import matplotlib
from distributed import Client

from fvsc.study import Study, local_cluster

matplotlib.use("Agg")

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
study = Study(None, [{"path": "plant.payload.mass", "uniform": [0.0, 5.0]},
                     {"path": "plant.friction_scale", "normal": [1.0, 0.1]}],
              runs=64, seed=7, sampling="lhs", cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])
with local_cluster(workers=2) as cluster, Client(cluster.address, timeout=60) as client:
    client.wait_for_workers(2, timeout=120)
    t0 = time.perf_counter()
    on_cluster = study.run(executor=client, chunk=16)
    elapsed = time.perf_counter() - t0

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
