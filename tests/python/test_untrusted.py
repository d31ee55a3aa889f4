"""Issue 24: run files, specs, tuning arguments and fuzzy text are untrusted input. Each test
names the row of the issue's table it covers; a crash would be a subprocess's death, so the
rows that used to crash run in one."""
import json
import os
import pathlib
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import fvsc
from fvsc import control, fuzzy, reference

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

ROOT = pathlib.Path(__file__).resolve().parents[2]
PUMA_URDF = ROOT / "crates/puma-dyn/data/puma560.urdf"


def run_py(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


def _short_scenario(tmp_path, duration=0.05, urdf=None):
    text = fvsc._fvsc.PAPER_TOML.replace("duration = 10.0", f"duration = {duration}")
    if urdf is not None:
        text = text.replace('robot = "puma560"', f'urdf = "{urdf}"', 1)
    path = tmp_path / "short.toml"
    path.write_text(text)
    return path


def _run_file(tmp_path, name="run.parquet"):
    r = fvsc.Robot.puma560().locked({"joint4": 0.0, "joint5": 0.0, "joint6": 0.0})
    res = fvsc.simulate(r, control.PD(kp=400.0, kv=40.0), reference.Step(0.0, 0.3), 0.05, 1e-3)
    path = tmp_path / name
    res.to_parquet(path)
    return path, res


def _chain_urdf(n):
    """A chain of ``n`` revolute joints (1 kg links 0.1 m apart) as URDF text."""
    links = "".join(f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" '
                    f'ixy="0" ixz="0" iyz="0"/></inertial></link>' for i in range(n + 1))
    joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                     f'<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/></joint>' for i in range(n))
    return f'<robot name="c">{links}{joints}</robot>'


def _rewrite(src, dst, summary=None, provenance=None, table=None):
    """A copy of the run file ``src`` with its metadata or columns replaced."""
    t = pq.read_table(str(src)) if table is None else table
    meta = dict(pq.read_table(str(src)).schema.metadata)
    if summary is not None:
        meta[b"fvsc.result"] = json.dumps(summary).encode()
    if provenance is not None:
        meta[b"fvsc.provenance"] = provenance if isinstance(provenance, bytes) else json.dumps(provenance).encode()
    pq.write_table(t.replace_schema_metadata(meta), str(dst))
    return dst


# Row 1: a factor path of 10^5 segments segfaulted (Python) and aborted (CLI).
def test_deep_factor_paths_are_typed_errors(tmp_path, fvsc_cli):
    p = run_py("""
        import fvsc
        try:
            fvsc.study.Study(None, [{"path": "plant.lock" + ".a" * 100000, "values": [1.0]}])
        except fvsc.FvscError as e:
            print("typed:", str(e)[:80])
    """)
    assert p.returncode == 0 and "typed: factors[0].path" in p.stdout, p.stdout + p.stderr
    f = tmp_path / "deep.toml"
    f.write_text('base = "paper"\n[[factors]]\npath = "plant.lock' + ".a" * 100000 + '"\nvalues = [1.0]\n')
    c = subprocess.run([str(fvsc_cli), "study", str(f), "--out", str(tmp_path / "o.csv")], capture_output=True,
                       text=True, timeout=60)
    assert c.returncode == 1 and "segments" in c.stderr, c.stderr[-300:]


# Row 2: fewer step targets than joints panicked in .metrics(transient=...).
def test_a_run_file_summary_that_disagrees_with_itself_is_refused(tmp_path):
    path, _ = _run_file(tmp_path)
    summary = json.loads(pq.read_table(str(path)).schema.metadata[b"fvsc.result"])
    assert summary["step"] is not None and len(summary["step"]) == 3
    short = dict(summary, step=summary["step"][:1])
    with pytest.raises(fvsc.FvscError, match="step"):
        fvsc.read_result(_rewrite(path, tmp_path / "bad.parquet", summary=short)).metrics(transient=0.01)


# Row 16: rows and joint counts that disagree with the steps, and a directory read as a dataset.
@pytest.mark.parametrize("change,match", [
    ({"steps": 501}, "rows"), ({"steps": 5, "full": False}, "rows"), ({"dof": 0}, "dof"),
    ({"dof": 6}, "metrics"), ({"control_dt": -1.0}, "control_dt"),
])
def test_run_file_sizes_are_checked(tmp_path, change, match):
    path, _ = _run_file(tmp_path)
    summary = json.loads(pq.read_table(str(path)).schema.metadata[b"fvsc.result"])
    with pytest.raises(fvsc.FvscError, match=match):
        fvsc.read_result(_rewrite(path, tmp_path / "bad.parquet", summary=dict(summary, **change)))


def test_a_directory_is_not_a_run_file(tmp_path):
    _run_file(tmp_path, "a.parquet")
    _run_file(tmp_path, "b.parquet")
    with pytest.raises(fvsc.FvscError, match="not a regular file"):
        fvsc.read_result(tmp_path)


# Row 3: a crafted robot model in a provenance panicked (short axes, a parent hole) or ran
# silently (a self-parent, a cycle, a zero axis).
@pytest.mark.parametrize("edit", ["short_axes", "hole", "self_parent", "cycle", "zero_axis"])
def test_crafted_models_in_a_provenance_are_refused(tmp_path, edit):
    path, _ = _run_file(tmp_path)
    prov = fvsc.read_result(path).provenance
    model = prov["robot"]["model"]
    if edit == "short_axes":
        model["axes"] = model["axes"][:-1]
    elif edit == "hole":
        del model["parents"][2]
    elif edit == "self_parent":
        model["parents"][1] = 1
    elif edit == "cycle":
        model["parents"][0], model["parents"][1] = 1, 0
    else:
        model["axes"][0] = [0.0, 0.0, 0.0]
    bad = _rewrite(path, tmp_path / "bad.parquet", provenance=prov)
    p = run_py(f"""
        import fvsc
        try:
            fvsc.rerun({str(bad)!r})
            print("ran")
        except fvsc.FvscError as e:
            print("typed:", type(e).__name__, e)
    """)
    assert p.returncode == 0 and "typed:" in p.stdout and "Panic" not in p.stdout + p.stderr, p.stdout + p.stderr


# Rows 5, 6, 7: a rerun read the URDF at the recorded path (edited: another run; missing: a
# temporary copy written through planted symlinks; a FIFO: a hang deaf to Ctrl-C).
def test_cli_run_files_rerun_from_their_embedded_urdf(tmp_path, fvsc_cli):
    arm = tmp_path / "arm.urdf"
    original = PUMA_URDF.read_text()
    arm.write_text(original)
    scen = _short_scenario(tmp_path, urdf=arm)
    out = tmp_path / "run.parquet"
    subprocess.run([str(fvsc_cli), "simulate", "--scenario", str(scen), "--case", "paper_fig", "--controller",
                    "pd_fvsc", "--out", str(out)], check=True, capture_output=True, timeout=120)
    first = fvsc.read_result(out)
    assert fvsc.read_result(out).provenance["robot"]["urdf"] == original
    arm.write_text(original.replace('<mass value="', '<mass value="1', 1))
    assert np.array_equal(fvsc.rerun(out).q, first.q)  # the recorded run, not the edited file
    arm.unlink()
    before = {p.name for p in pathlib.Path("/tmp").glob("fvsc-rerun-*")}
    assert np.array_equal(fvsc.rerun(out).q, first.q)
    assert {p.name for p in pathlib.Path("/tmp").glob("fvsc-rerun-*")} == before
    os.mkfifo(arm)
    p = run_py(f"""
        import fvsc
        r = fvsc.rerun({str(out)!r})
        print("rows", len(r.t))
    """, timeout=60)
    assert "rows 51" in p.stdout, p.stdout + p.stderr


@pytest.mark.parametrize("target", ["/dev/zero", "/etc/passwd", "/proc/self/environ"])
def test_a_provenance_naming_a_system_file_is_never_read(tmp_path, fvsc_cli, target):
    scen = _short_scenario(tmp_path)
    out = tmp_path / "run.parquet"
    subprocess.run([str(fvsc_cli), "simulate", "--scenario", str(scen), "--case", "paper_fig", "--controller",
                    "pd", "--out", str(out)], check=True, capture_output=True, timeout=120)
    prov = fvsc.read_result(out).provenance
    prov["scenario"]["plant"].pop("robot")
    prov["scenario"]["plant"]["urdf"] = target
    prov["robot"] = {"path": target}
    bad = _rewrite(out, tmp_path / "bad.parquet", provenance=prov)
    p = run_py(f"""
        import fvsc
        try:
            fvsc.rerun({str(bad)!r})
        except fvsc.FvscError as e:
            print("typed:", e)
    """, timeout=60)
    assert "typed:" in p.stdout and "robot.urdf" in p.stdout and "embed" in p.stdout, p.stdout + p.stderr


# Row 8: a bad --out failed after every run had finished.
@pytest.mark.parametrize("where", ["missing/out.parquet", "file/out.parquet", "out.txt"])
def test_study_outputs_are_checked_before_the_first_run(tmp_path, fvsc_cli, where):
    (tmp_path / "file").write_text("a regular file")
    study = tmp_path / "study.toml"
    # About 200 s of runs: a check made after them would time out.
    study.write_text('base = "paper"\ncontrollers = ["pd_fvsc"]\nruns = 400\n'
                     '[[factors]]\npath = "plant.friction_scale"\nuniform = [0.9, 1.1]\n')
    t0 = time.perf_counter()
    c = subprocess.run([str(fvsc_cli), "study", str(study), "--out", str(tmp_path / where)], capture_output=True,
                       text=True, timeout=60)
    assert c.returncode == 1 and "--out" in c.stderr, c.stderr
    assert time.perf_counter() - t0 < 30
    s = fvsc.study.Study(None, [{"path": "plant.friction_scale", "uniform": [0.9, 1.1]}], runs=400)
    with pytest.raises(fvsc.FvscError, match="extension|directory"):
        s.to_parquet(str(tmp_path / where))


# Row 17: a writer killed mid-write destroyed the previous file.
def test_a_failed_write_leaves_the_previous_file(tmp_path, monkeypatch):
    path, res = _run_file(tmp_path)
    before = path.read_bytes()

    def dies(table, where, **kw):
        pathlib.Path(where).write_bytes(b"PAR1 partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(pq, "write_table", dies)
    with pytest.raises(KeyboardInterrupt):
        res.to_parquet(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.parquet"]


def test_the_cli_writes_through_a_temporary_file(tmp_path, fvsc_cli):
    # The output is replaced by a rename, never written through: a symlink planted at the
    # output's name is replaced, and the file it points to is untouched.
    victim = tmp_path / "victim"
    victim.write_text("precious")
    out = tmp_path / "run.csv"
    out.symlink_to(victim)
    subprocess.run([str(fvsc_cli), "simulate", "--scenario", str(_short_scenario(tmp_path)), "--out", str(out)],
                   check=True, capture_output=True, timeout=120)
    assert victim.read_text() == "precious"
    assert not out.is_symlink() and out.read_text().startswith("t,q_0")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "short.toml", "victim"]


# Row 9: to_fcl wrote names that from_fcl rejects.
@pytest.mark.parametrize("name", ["end_effector_error", "END_VAR", "FUZZIFY", "DEFUZZIFY", "RuleBlock"])
def test_fcl_export_refuses_names_it_cannot_read_back(name):
    e = fuzzy.Engine()
    e.add_input(name, -1, 1, [("N", fuzzy.Triangle(-1, -1, 0)), ("P", fuzzy.Triangle(0, 1, 1))])
    e.add_output("u", -1, 1, [("N", fuzzy.Triangle(-1, -1, 0)), ("P", fuzzy.Triangle(0, 1, 1))])
    e.add_rule(f"if {name} is N then u is P")
    e.to_fis()  # .fis quotes names
    with pytest.raises(fvsc.FvscError, match="FCL keyword"):
        e.to_fcl()


# Row 10: an output universe wider than f64::MAX returned the default as if no rule fired.
@pytest.mark.parametrize("integration", ["midpoint", "grid", "exact"])
def test_a_universe_whose_width_overflows_is_refused(integration):
    with pytest.raises(fvsc.FvscError):
        e = fuzzy.Engine("mamdani", integration=integration)
        e.add_input("x", -1, 1, [("A", fuzzy.Triangle(-1, 0, 1))])
        e.add_output("u", -9e307, 9e307, [("A", fuzzy.Triangle(-9e307, 0, 9e307))])
        e.add_rule("if x is A then u is A")
        e.evaluate(np.array([0.0]))


# Row 11: 64 000 comments on one line took ~20 s (quadratic), holding the GIL.
def test_comment_scanning_is_linear():
    text = fuzzy.Engine.from_fis(ROOT / "tests/fixtures/fis/tipper.fis").to_fcl()
    heavy = text.replace("VAR_INPUT", "VAR_INPUT " + "(* x *)" * 64000, 1)
    t = time.perf_counter()
    fuzzy.Engine.from_fcl(heavy)
    # A hang bound, not a speed claim: the quadratic scan took ~20 s, the linear one milliseconds.
    assert time.perf_counter() - t < 5.0


# Row 12: fvsc codegen of a 400-link chain took 2.9 GB, of 800 links it aborted.
def test_codegen_input_is_bounded(tmp_path, fvsc_cli):
    n = 800
    urdf = tmp_path / "chain.urdf"
    urdf.write_text(_chain_urdf(n))
    c = subprocess.run([str(fvsc_cli), "codegen", str(urdf), "--out", str(tmp_path / "k.rs")], capture_output=True,
                       text=True, timeout=60)
    assert c.returncode == 1 and "MAX_CODEGEN_JOINTS" in c.stderr, c.stderr
    assert not (tmp_path / "k.rs").exists()


# Row 13: tune took a misspelt objective (value nan, feasible), seeds=0 (inf), trials=1.5 (one
# trial) and a sampler whose package is missing (ModuleNotFoundError).
@pytest.mark.parametrize("kw,match", [
    ({"objective": "rms_eror"}, "objective"), ({"seeds": 0}, "seeds"), ({"trials": 1.5}, "trials"),
    ({"trials": 0}, "trials"), ({"constraints": {"overshot": 1.0}}, "constraints"),
    ({"constraints": {"rms_error": float("nan")}}, "constraints"), ({"sampler": "grid"}, "sampler"),
])
def test_tune_arguments_are_checked_up_front(kw, match):
    pytest.importorskip("optuna")
    space = {"controllers.pd.kp[0]": (100.0, 1000.0)}
    with pytest.raises(fvsc.FvscError, match=match):
        fvsc.tune(None, "pd", space, **kw)


@pytest.mark.parametrize("space", [{"controllers.pd.kp[0]": (1000.0, 100.0)},
                                   {"controllers.pd.kp[0]": (float("nan"), 1.0)},
                                   {"controllers.pd.kp[0]": (0.0, 1.0, "log")},
                                   {"controllers.pd.kp[0]": (1.0, float("inf"))}])
def test_tune_bounds_are_checked(space):
    with pytest.raises(fvsc.FvscError, match="space"):
        fvsc.tune(None, "pd", space)


def test_tune_refuses_a_metric_that_does_not_apply(tmp_path):
    pytest.importorskip("optuna")
    scen = _short_scenario(tmp_path, 0.2)
    with pytest.raises(fvsc.FvscError, match="does not apply"):
        fvsc.tune(str(scen), "pd", {"controllers.pd.kp[0]": (100.0, 1000.0)}, objective="settling_time",
                  case="paper_fig", seeds=1, trials=1)


def test_cmaes_is_either_available_or_a_typed_error(tmp_path):
    pytest.importorskip("optuna")
    import importlib.util

    space = {"controllers.pd.kp[0]": (100.0, 1000.0), "controllers.pd.kv[0]": (5.0, 50.0)}
    if importlib.util.find_spec("cmaes") is None:
        with pytest.raises(fvsc.FvscError, match="cmaes"):
            fvsc.tune(None, "pd", space, sampler="cmaes")
    else:
        best = fvsc.tune(str(_short_scenario(tmp_path, 0.2)), "pd", space, sampler="cmaes", case="paper_fig",
                         seeds=1, trials=3)
        assert len(best.trials) == 3 and np.isfinite(best.value)


# Row 14: a failed law step left its state changed (S = -inf, every later step failing).
PAPER_LAWS = fvsc.study.Study(None).spec["scenario"]["controllers"]


@pytest.mark.parametrize("name", sorted(PAPER_LAWS))
def test_a_failed_step_leaves_the_law_as_it_was(name):
    robot = fvsc.Robot.puma560().locked({"joint4": 0.0, "joint5": 0.0, "joint6": 0.0})
    law = control.Law.from_spec(PAPER_LAWS[name], model=robot)
    z, one = np.zeros(3), np.full(3, 0.1)
    for _ in range(3):
        law.step(one, z, z, z, z, 1e-3)
    before = law._rust._state()
    with pytest.raises(fvsc.FvscError):
        law.step(np.full(3, 1e308), z, np.full(3, -1e308), z, z, 1e-3)
    assert law._rust._state() == before
    assert np.all(np.isfinite(law.step(one, z, z, z, z, 1e-3)))


# Row 15: untyped exceptions for bad provenance JSON, truncated or non-Parquet files, string
# columns, run_chunk([-1]), Study("/missing"), plot_surface(inputs={"c": "x"}).
def test_malformed_run_files_are_fvsc_errors(tmp_path):
    path, _ = _run_file(tmp_path)
    cases = {
        "json": _rewrite(path, tmp_path / "j.parquet", provenance=b"{not json"),
        "list": _rewrite(path, tmp_path / "l.parquet", provenance=[1, 2]),
        "keys": _rewrite(path, tmp_path / "k.parquet", provenance={"kind": "simulate"}),
        "cut": tmp_path / "cut.parquet",
        "text": tmp_path / "text.parquet",
        "missing": tmp_path / "missing.parquet",
        "string": _rewrite(path, tmp_path / "s.parquet", table=pq.read_table(str(path)).set_column(
            1, "q_1", pa.array(["x"] * len(pq.read_table(str(path)))))),
    }
    cases["cut"].write_bytes(path.read_bytes()[:200])
    cases["text"].write_text("t,q_1\n0,0\n")
    for what, p in cases.items():
        for fn in (fvsc.read_result, fvsc.rerun):
            try:
                fn(p)
            except fvsc.FvscError:
                continue
            except Exception as e:  # noqa: BLE001 - the point: nothing but FvscError
                pytest.fail(f"{what} via {fn.__name__}: {type(e).__name__}: {e}")
            if (fn is fvsc.read_result and what == "keys") or (fn is fvsc.rerun and what == "string"):
                continue  # read_result needs no provenance; rerun reads the provenance only
            pytest.fail(f"{what} via {fn.__name__}: accepted")


def test_other_bad_arguments_are_fvsc_errors(tmp_path):
    from fvsc.study import Study, run_chunk

    with pytest.raises(fvsc.FvscError):
        Study("/missing/scenario.toml")
    spec = Study(None, runs=1)._spec
    with pytest.raises(fvsc.FvscError):
        run_chunk(spec, [-1])
    e = fuzzy.Engine()
    for name in ("a", "b", "c"):
        e.add_input(name, -1, 1, [("N", fuzzy.Triangle(-1, -1, 1)), ("P", fuzzy.Triangle(-1, 1, 1))])
    e.add_output("u", -1, 1, [("N", fuzzy.Triangle(-1, -1, 1)), ("P", fuzzy.Triangle(-1, 1, 1))])
    e.add_rule("if a is N then u is P")
    for bad in ("x", float("nan"), None):
        with pytest.raises(fvsc.FvscError):
            e.plot_surface("a", "b", inputs={"c": bad})


# Row 18: the grid's size wrapped (2e20 points accepted as 32; 2^64 as "0 runs").
def test_grid_sizes_that_overflow_are_refused():
    factors = [{"path": "plant.friction_scale", "values": list(np.linspace(1, 2, 65536))} for _ in range(4)]
    with pytest.raises(fvsc.FvscError, match="2\\^64"):
        fvsc.study.Study(None, factors)


# Row 19: a case or controller name with a comma made the CSV unreadable.
def test_study_csv_quotes_names(tmp_path, fvsc_cli):
    pd = pytest.importorskip("pandas")
    text = fvsc._fvsc.PAPER_TOML.replace("duration = 10.0", "duration = 0.05")
    text = text.replace("[controllers.pd_gravity]", '[controllers."pd, tuned"]', 1)
    (tmp_path / "s.toml").write_text(text)
    study = tmp_path / "study.toml"
    study.write_text('base = "s.toml"\ncontrollers = ["pd, tuned"]\ncases = ["paper_fig"]\nruns = 2\n'
                     '[[factors]]\npath = "plant.friction_scale"\nuniform = [0.9, 1.1]\n')
    out = tmp_path / "out.csv"
    subprocess.run([str(fvsc_cli), "study", str(study), "--out", str(out)], check=True, capture_output=True,
                   timeout=120)
    df = pd.read_csv(out)
    assert list(df["controller"]) == ["pd, tuned"] * 2 and "rms_error_1" in df.columns


# Row 20: comments after text, directives inside block comments, duplicate consequents,
# directives for missing outputs, bad rule indices, out-of-range thresholds.
TIPPER = ROOT / "tests/fixtures/fis/tipper.fis"


def test_fis_and_fcl_edge_syntax():
    fis = TIPPER.read_text()
    fcl = fuzzy.Engine.from_fis(TIPPER).to_fcl()
    ref, ref_fcl = fuzzy.Engine.from_fis(TIPPER), fuzzy.Engine.from_fcl(fcl)
    x = np.array([[5.0, 5.0]])
    # '#' after text is a comment in both formats.
    assert np.array_equal(fuzzy.Engine.from_fis(fis.replace("[System]", "[System] # the system", 1)).evaluate(x),
                          ref.evaluate(x))
    assert np.array_equal(fuzzy.Engine.from_fcl(fcl.replace("VAR_INPUT", "VAR_INPUT # inputs", 1)).evaluate(x),
                          ref_fcl.evaluate(x))
    # A directive inside a block comment is comment text.
    wrapped = fcl.replace("VAR_INPUT", "(*\n// fvsc: activation threshold 0.9\n*)\nVAR_INPUT", 1)
    assert fuzzy.Engine.from_fcl(wrapped).evaluate(x).tolist() == ref_fcl.evaluate(x).tolist()
    with pytest.raises(fvsc.FvscError, match="line"):
        fuzzy.Engine.from_fcl(fcl.replace("VAR_INPUT", "// fvsc: activation threshold 7\nVAR_INPUT", 1))
    with pytest.raises(fvsc.FvscError, match="line 1"):
        fuzzy.Engine.from_fis("% fvsc: activation threshold 7\n" + fis)
    with pytest.raises(fvsc.FvscError, match="line 1"):
        fuzzy.Engine.from_fis("% fvsc: output 9 no_fire default 0\n" + fis)
    # A rule naming the output twice.
    out = ref.outputs[0].name
    terms = [t[0] for t in ref.outputs[0].terms]
    rule_line = next(l for l in fcl.splitlines() if l.strip().startswith("RULE 1"))
    twice = rule_line.rstrip(";") + f" and {out} is {terms[0]};"
    with pytest.raises(fvsc.FvscError, match="twice"):
        fuzzy.Engine.from_fcl(fcl.replace(rule_line, twice))
    # .fis rule indices beyond the terms, or no consequent at all, fail at load with the line.
    lines = fis.splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip() == "[Rules]") + 1
    for bad in ("9 1, 1 (1) : 1", "1 1, 0 (1) : 1"):
        text = "\n".join(lines[:k] + [bad] + lines[k + 1:])
        with pytest.raises(fvsc.FvscError, match=f"line {k + 1}"):
            fuzzy.Engine.from_fis(text)


# Row 21: forward_dynamics on a 5000-joint chain ignored Ctrl-C for 100 s; simulate --out x.txt
# silently wrote CSV.
def test_dense_dynamics_are_bounded_and_cli_outputs_are_named(tmp_path, fvsc_cli):
    n = 1500
    r = fvsc.Robot.from_urdf_string(_chain_urdf(n))
    z = np.zeros(n)
    with pytest.raises(fvsc.FvscError, match="aba"):
        r.forward_dynamics(z, z, z)
    assert r.aba(z, z, z).shape == (n,)
    c = subprocess.run([str(fvsc_cli), "simulate", "--out", str(tmp_path / "x.txt")], capture_output=True,
                       text=True, timeout=60)
    assert c.returncode == 1 and ".parquet, .csv" in c.stderr, c.stderr


# Fuzzers (bounded: a fixed number of examples, no deadline on a loaded machine).
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

JSON_LEAF = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=True),
                      st.text(max_size=12), st.just([]), st.just({}), st.lists(st.integers(-3, 10), max_size=4))
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))


def _mutate(doc, path, value):
    """``doc`` with the entry at ``path`` (a list of keys/indices into dicts and lists) replaced
    by ``value`` (or deleted when ``value`` is the string ``"<del>"``)."""
    cur = doc
    for k in path[:-1]:
        if isinstance(cur, dict) and cur:
            cur = cur[list(cur)[k % len(cur)]]
        elif isinstance(cur, list) and cur:
            cur = cur[k % len(cur)]
        else:
            return doc
    if isinstance(cur, dict) and cur:
        key = list(cur)[path[-1] % len(cur)]
        if value == "<del>":
            del cur[key]
        else:
            cur[key] = value
    elif isinstance(cur, list) and cur:
        cur[path[-1] % len(cur)] = value
    return doc


@pytest.fixture(scope="module")
def run_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    path, _ = _run_file(d)
    meta = pq.read_table(str(path)).schema.metadata
    return d, path, json.loads(meta[b"fvsc.result"]), json.loads(meta[b"fvsc.provenance"])


@SETTINGS
@given(which=st.sampled_from(["summary", "provenance"]), path=st.lists(st.integers(0, 50), min_size=1, max_size=5),
       value=st.one_of(JSON_LEAF, st.just("<del>")))
def test_fuzz_run_file_metadata(run_files, which, path, value):
    d, src, summary, prov = run_files
    summary, prov = json.loads(json.dumps(summary)), json.loads(json.dumps(prov))
    if which == "summary":
        summary = _mutate(summary, path, value)
    else:
        prov = _mutate(prov, path, value)
    bad = _rewrite(src, d / "mutated.parquet", summary=summary, provenance=prov)
    listing = sorted(p.name for p in d.iterdir())
    for fn in (fvsc.read_result, fvsc.rerun):
        try:
            fn(bad)
        except fvsc.FvscError:
            pass
        except MemoryError:
            pass
    assert sorted(p.name for p in d.iterdir()) == listing  # nothing written beside it


@SETTINGS
@given(path=st.lists(st.sampled_from(["plant", "cases", "paper_fig", "controllers", "pd", "kp", "kp[0]",
                                      "kp[99]", "hardware", "delay", "lock", "a", "", "x[", "[1]"]),
                     min_size=1, max_size=8).map(".".join),
       values=st.lists(JSON_LEAF, min_size=1, max_size=3), runs=st.integers(-2, 3))
def test_fuzz_study_specs(path, values, runs):
    try:
        fvsc.study.Study(None, [{"path": path, "values": values}], runs=runs)
    except fvsc.FvscError:
        pass


NAME = st.one_of(st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,12}", fullmatch=True),
                 st.sampled_from(["END_VAR", "end_x", "Fuzzify", "DEFUZZIFY", "RULEBLOCK", "Term", "range", "if",
                                  "not", "with", "REAL", "ACT", "Method", "function_block"]))


@SETTINGS
@given(names=st.lists(NAME, min_size=4, max_size=4, unique=True))
def test_fuzz_exports_always_read_back(names):
    """``to_fcl``/``to_fis`` of generated names: a typed refusal, or text that reads back with the
    same names."""
    x, u, t1, t2 = names
    try:
        e = fuzzy.Engine()
        e.add_input(x, -1, 1, [(t1, fuzzy.Triangle(-1, -1, 0)), (t2, fuzzy.Triangle(0, 1, 1))])
        e.add_output(u, -1, 1, [(t1, fuzzy.Triangle(-1, -1, 0)), (t2, fuzzy.Triangle(0, 1, 1))])
        e.add_rule(f"if {x} is {t1} then {u} is {t2}")
    except fvsc.FvscError:
        return
    for export, load in ((e.to_fcl, fuzzy.Engine.from_fcl), (e.to_fis, fuzzy.Engine.from_fis)):
        try:
            text = export()
        except fvsc.FvscError:
            continue
        back = load(text)
        assert [v.name for v in back.inputs] == [x] and [v.name for v in back.outputs] == [u]
