"""fvsc.study on every core and on a real Dask cluster: a scheduler and two single-threaded
workers started here with the ``dask`` CLIs on 127.0.0.1, bounded in time, always torn down."""
import hashlib
import os
import json
import pickle
import signal
import subprocess
import sys
import time

import pytest

import fvsc
from fvsc.study import Study

pd = pytest.importorskip("pandas")
distributed = pytest.importorskip("distributed")



def _short_scenario(tmp_path, duration=2.0):
    path = tmp_path / "short.toml"
    path.write_text(fvsc._fvsc.PAPER_TOML.replace("duration = 10.0", f"duration = {duration}"))
    return str(path)


def _monte_carlo(scenario, runs=250):
    return Study(scenario, [{"path": "plant.payload.mass", "uniform": [0.0, 5.0]},
                            {"path": "plant.friction_scale", "normal": [1.0, 0.1]}],
                 runs=runs, seed=3, sampling="lhs", cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])


@pytest.fixture(scope="module")
def cluster():
    with fvsc.study.local_cluster(workers=2) as c, distributed.Client(c.address, timeout=60) as client:
        client.wait_for_workers(2, timeout=120)
        yield client, c.processes


def test_a_500_run_monte_carlo_on_the_cluster_equals_the_local_run(cluster, tmp_path):
    client, _ = cluster
    study = _monte_carlo(_short_scenario(tmp_path))
    assert study.size == (250, 500)
    local = study.run()
    remote = study.run(executor=client, chunk=60)
    assert len(local) == 500 and local["error"].isna().all()
    pd.testing.assert_frame_equal(local, remote)
    assert list(remote["run"]) == list(range(500))


def test_killing_a_worker_mid_study_still_returns_every_row_once(cluster, tmp_path):
    client, procs = cluster
    study = _monte_carlo(_short_scenario(tmp_path, 3.0))
    local = study.run()
    [spec] = client.scatter([study._spec], broadcast=True, hash=False)
    chunks = [list(range(a, min(a + 25, 500))) for a in range(0, 500, 25)]
    futures = client.map(fvsc.study.run_chunk, [spec] * len(chunks), chunks, pure=False)
    deadline = time.monotonic() + 60
    while sum(f.done() for f in futures) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    victim = procs[2]
    os.killpg(victim.pid, signal.SIGKILL)
    victim.wait(timeout=10)
    rows = [r for part in client.gather(futures) for r in part]
    remote = study.frame(rows)
    assert sorted(remote["run"]) == list(range(500))  # every row, none twice
    pd.testing.assert_frame_equal(local, remote)


def test_an_invalid_study_fails_before_any_task_is_sent(cluster):
    client, _ = cluster

    def counter():
        return client.run_on_scheduler(lambda dask_scheduler: (len(dask_scheduler.tasks),
                                                               dask_scheduler.transition_counter))

    # Let the earlier tests' futures be forgotten, then no task may appear.
    deadline, before = time.monotonic() + 30, counter()
    while (before[0] or before != counter()) and time.monotonic() < deadline:
        time.sleep(0.2)
        before = counter()
    with pytest.raises(fvsc.FvscError, match=r"controllers\.pd\.kp: must be finite and >= 0, got -1"):
        Study(None, [{"path": "controllers.pd.kp", "values": [-1.0, 100.0]}]).run(executor=client)
    with pytest.raises(fvsc.FvscError, match=r"factors\[0\]\.uniform"):
        Study(None, [{"path": "plant.mass_scale", "uniform": [1.2, 0.8]}]).run(executor=client)
    assert counter() == before == (0, before[1])


def _digest(threads, scenario):
    code = ("import hashlib, sys; from tests.python.test_study import _monte_carlo; "
            f"df = _monte_carlo({scenario!r}, runs=40).run(); "
            "print(hashlib.sha256(df.to_csv(index=False).encode()).hexdigest())")
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    return subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True,
                          check=True, timeout=300).stdout.strip()


def test_the_same_study_on_1_2_and_7_threads_gives_identical_frames(tmp_path):
    scenario = _short_scenario(tmp_path, 1.0)
    digests = {t: _digest(t, scenario) for t in (1, 2, 7)}
    assert len(set(digests.values())) == 1, digests
    df = _monte_carlo(scenario, runs=40).run()
    assert hashlib.sha256(df.to_csv(index=False).encode()).hexdigest() == digests[1]
    # A subset of the runs equals the same rows of the whole study.
    part = df.iloc[[3, 17, 42, 79]].reset_index(drop=True)
    rows = fvsc.study.run_chunk(_monte_carlo(scenario, runs=40)._spec, [3, 17, 42, 79])
    pd.testing.assert_frame_equal(_monte_carlo(scenario, runs=40).frame(rows), part)


def test_a_study_pickles_and_writes_parquet_with_its_spec(tmp_path):
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    study = _monte_carlo(_short_scenario(tmp_path, 0.5), runs=3)
    again = pickle.loads(pickle.dumps(study))
    assert again == study and again.size == study.size
    df = study.to_parquet(str(tmp_path / "s.parquet"))
    back = pq.read_table(str(tmp_path / "s.parquet"))
    pd.testing.assert_frame_equal(back.to_pandas(), df)
    assert json.loads(back.schema.metadata[b"fvsc.study"].decode()) == study.spec
    import matplotlib

    matplotlib.use("Agg")
    fig = study.plot(df, metric="rms_error_2", factor="plant.payload.mass")
    assert len(fig.axes) == 2 and len(fig.axes[1].collections) == 2  # one scatter per controller
    # Labels say the metric, which joint (from 0) and the unit.
    assert fig.axes[0].get_ylabel() == "rms error, joint 2 (0-based) (rad)"
    assert fig.axes[1].get_xlabel() == "plant.payload.mass (kg)"
    with pytest.raises(fvsc.ArgumentError, match=r"metric 'rms_error_3' is not a column of the frame \(they are "):
        study.plot(df, metric="rms_error_3")


def test_the_shipped_robustness_study_runs_from_its_file():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    study = Study.from_file(os.path.join(root, "crates/fvsc-sim/scenarios/robustness.toml"))
    assert study.size == (50, 250)
    spec = study.spec
    assert [f["path"] for f in spec["factors"]] == ["plant.payload.mass", "plant.mass_scale", "plant.friction_scale"]


def test_tune_improves_on_the_scenario_gains_under_frozen_noise_and_reports_every_trial():
    pytest.importorskip("optuna")
    space = {"controllers.pd.kp[1]": (500.0, 20000.0, "log"), "controllers.pd.kv[1]": (20.0, 1000.0, "log")}
    r = fvsc.tune(None, "pd", space, objective="rms_error", constraints={"chattering": 5000.0}, trials=12, seeds=3,
                  seed=2)
    assert len(r.trials) == 12 and list(r.trials["number"]) == list(range(12))
    # Trial 0 is the file's own gains; the best is at least as good and meets the constraint.
    assert r.trials.loc[0, "controllers.pd.kp[1]"] == 4011.0
    assert r.value <= r.trials.loc[0, "objective"] and r.feasible
    assert r.law["kp"][1] == r.params["controllers.pd.kp[1]"] and r.law["kp"][0] == 3565.0
    fvsc.control.Law.from_spec(r.law)  # a valid law
    again = pickle.loads(pickle.dumps(r))
    assert again.params == r.params and again.value == r.value and again.trials.equals(r.trials)
    with pytest.raises(fvsc.ArgumentError, match="not a parameter of controllers.pd"):
        fvsc.tune(None, "pd", {"plant.mass_scale": (0.5, 1.5)}, trials=1)
    with pytest.raises(fvsc.ArgumentError, match="sampler"):
        fvsc.tune(None, "pd", space, trials=1, sampler="grid")


def test_the_cli_writes_the_same_frame_to_parquet(tmp_path, fvsc_cli):
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    short = _short_scenario(tmp_path, 0.5)
    study_file = tmp_path / "study.toml"
    study_file.write_text(f'base = "{os.path.basename(short)}"\ncases = ["paper_fig_noise"]\n'
                          'controllers = ["pd", "pd_fvsc"]\nruns = 5\nseed = 4\nsampling = "lhs"\n'
                          '[[factors]]\npath = "plant.payload.mass"\nuniform = [0.0, 5.0]\n'
                          '[[factors]]\npath = "plant.mass_scale"\nvalues = [0.9, [1.0, 1.0, 1.2, 1.0, 1.0, 1.0]]\n')
    out = tmp_path / "cli.parquet"
    subprocess.run([str(fvsc_cli), "study", str(study_file), "--out", str(out)],
                   check=True, capture_output=True, timeout=300)
    table = pq.read_table(str(out))
    cli = table.to_pandas()
    cli["error"] = cli["error"].astype(object).where(cli["error"].notna(), None)
    study = Study.from_file(str(study_file))
    py = study.run()
    # A factor column of mixed values (numbers and lists) is the values' JSON text in the file.
    import json

    py["plant.mass_scale"] = py["plant.mass_scale"].map(lambda v: json.dumps(v, separators=(",", ":")))
    pd.testing.assert_frame_equal(cli, py, check_dtype=False)
    assert json.loads(table.schema.metadata[b"fvsc.study"].decode()) == study.spec


def test_local_cluster_checks_its_arguments_and_tears_down_on_error():
    with pytest.raises(fvsc.ArgumentError, match=r"workers must be an integer in 1\.\.256, got 0"):
        with fvsc.study.local_cluster(workers=0):
            pass
    with pytest.raises(RuntimeError, match="inside"):
        with fvsc.study.local_cluster(workers=1) as c:
            procs = c.processes
            assert len(procs) == 2 and c.address.startswith("tcp://127.0.0.1:")
            raise RuntimeError("inside")
    assert all(p.poll() is not None for p in procs)  # scheduler and worker are gone
    copy = pickle.loads(pickle.dumps(c))
    assert copy.address == c.address and copy.processes == []
