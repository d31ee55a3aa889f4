"""The command line in the wheel: ``fvsc`` (the console script) and ``python -m fvsc`` run the Rust
command line (``crates/fvsc-cli``) inside the extension, the same code as the ``fvsc`` binary:
the same subcommands, messages and outputs; errors name the valid choices and point at the line;
progress has the count, the rate, the time elapsed and the time left; Ctrl-C stops a run."""
from __future__ import annotations

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest

import fvsc
import fvsc.data

SUBCOMMANDS = ["reproduce", "simulate", "study", "compare", "codegen", "pil"]


def module(*args: str, cwd: pathlib.Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fvsc", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def test_version_on_the_console_script_and_the_module():
    want = f"fvsc {fvsc.__version__}"
    assert module("--version").stdout.strip() == want
    script = shutil.which("fvsc", path=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    assert script is not None, "pip install puts an fvsc command beside the interpreter"
    run = subprocess.run([script, "--version"], capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout.strip()) == (0, want)


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_every_subcommand_is_there_with_its_help(command):
    run = module(command, "--help")
    assert run.returncode == 0, run.stderr
    assert f"Usage: python -m fvsc {command}" in run.stdout


def test_the_module_and_the_binary_are_one_implementation(fvsc_cli, tmp_path):
    """The same run, through the binary and through the module: the same bytes out."""
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    args = ["simulate", "--controller", "pd", "--case", "paper_fig", "--every", "50"]
    ra = subprocess.run([str(fvsc_cli), *args, "--out", str(a)], capture_output=True, text=True, timeout=300)
    rb = module(*args, "--out", str(b))
    assert ra.returncode == rb.returncode == 0, (ra.stderr, rb.stderr)
    assert a.read_bytes() == b.read_bytes()
    assert ra.stdout.replace(str(a), "OUT") == rb.stdout.replace(str(b), "OUT")


def test_unknown_names_list_the_valid_ones(tmp_path):
    run = module("simulate", "--case", "nope", "--out", str(tmp_path / "x.csv"))
    assert run.returncode == 1
    assert run.stderr.startswith('fvsc: cases: no case named "nope" (the scenario has "paper_fig", '), run.stderr
    run = module("simulate", "--controller", "pid", "--out", str(tmp_path / "x.csv"))
    assert 'no controller named "pid" (the scenario has "pd", "pd_gravity", ' in run.stderr
    assert not (tmp_path / "x.csv").exists()


def test_simulate_writes_by_the_extension_and_refuses_others(tmp_path):
    run = module("simulate", "--out", str(tmp_path / "run.txt"))
    assert run.returncode == 1
    assert "--out" in run.stderr and '(got "txt")' in run.stderr, run.stderr
    run = module("simulate", "--controller", "pd", "--out", str(tmp_path / "run.parquet"))
    assert run.returncode == 0, run.stderr
    assert fvsc.read_result(tmp_path / "run.parquet").q.shape[1] == 3


def test_a_key_typo_in_a_study_file_is_reported_at_its_line(tmp_path):
    text = fvsc.data.read_text("robustness.toml")
    lines = text.splitlines()
    n = next(i for i, line in enumerate(lines) if line.startswith("runs")) + 1
    lines[n - 1] = lines[n - 1].replace("runs", "rusn", 1)
    study = tmp_path / "typo.toml"
    study.write_text("\n".join(lines) + "\n")
    run = module("study", str(study), "--out", str(tmp_path / "x.csv"))
    assert run.returncode == 1
    assert run.stderr.startswith(f"fvsc: {study}:{n}:1: rusn: unknown field `rusn`"), run.stderr
    # Python reads it with the same Rust code: the same place, as a ValueError.
    with pytest.raises(ValueError, match=rf"^{study}:{n}:1: rusn: unknown field"):
        fvsc.study.Study.from_file(study)


def test_a_scenario_typo_is_reported_at_its_line_from_python_too(tmp_path):
    text = fvsc.data.read_text("paper.toml").replace("kv =", "kvv =", 1)
    n = next(i for i, line in enumerate(text.splitlines()) if line.startswith("kvv")) + 1
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    with pytest.raises(fvsc.FvscError, match=rf"^{path}:{n}:1: controllers.pd.kvv: unknown field `kvv`: law pd "
                                             r"takes `kp`, `kv`, `torque_limit`$"):
        fvsc.reproduce(path)
    run = module("reproduce", "--scenario", str(path))
    assert run.stderr.startswith(f"fvsc: {path}:{n}:1: controllers.pd.kvv"), run.stderr


def test_study_progress_has_the_count_the_rate_and_the_time_left(tmp_path):
    run = module("study", str(fvsc.data.path("robustness.toml")), "--out", str(tmp_path / "r.parquet"))
    assert run.returncode == 0, run.stderr
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("250/250 runs, ") and " runs/s, elapsed " in last and ", ETA " in last, run.stderr
    assert "250 runs (50 points)" in run.stdout


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_stops_a_study_and_writes_nothing(tmp_path):
    out = tmp_path / "r.parquet"
    # The robustness study with 40x its points (10 000 runs, about two minutes on two cores):
    # the packaged 250 runs can end before the signal arrives, now that its plants share lanes.
    study = tmp_path / "long.toml"
    text = fvsc.data.path("robustness.toml").read_text()
    assert "\nruns = 50\n" in text
    study.write_text(text.replace("\nruns = 50\n", "\nruns = 2000\n"))
    # Python installs its Ctrl-C handler only over SIGINT's default action: started from a
    # background job of a non-interactive shell, this test's process (and so the command) would
    # inherit SIGINT as ignored, and the study would rightly run to its end. The signal goes in
    # once the first progress line shows the study running.
    p = subprocess.Popen([sys.executable, "-m", "fvsc", "study", str(study), "--out",
                          str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_default_sigint)
    try:
        first = p.stderr.readline()
        assert "/10000 runs" in first, first
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130, first + err
    assert "interrupted" in err
    assert not out.exists()


def test_python_progress_is_tqdm_or_the_command_line_s_own_line(capsys, monkeypatch):
    from fvsc import _progress

    # The same line as the Rust command line's (crates/fvsc-cli/src/progress.rs's test).
    assert _progress.line(100, 400, "runs", 2.0) == "100/400 runs, 50.0 runs/s, elapsed 2.0 s, ETA 6.0 s"
    assert _progress.line(1, 61, "runs", 5.0) == "1/61 runs, 0.2 runs/s, elapsed 5.0 s, ETA 5 min 00 s"
    study = fvsc.study.Study(None, [{"path": "plant.payload.mass", "values": [0.0, 1.0]}], cases=["paper_fig"],
                             controllers=["pd"])
    rows = study.rows(progress=True)
    assert len(rows) == 2 and "2/2" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # no tqdm: the plain line
    again = study.rows(progress=True)
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("2/2 runs, ") and ", ETA " in err[-1], err
    assert again == rows
    study.rows()
    assert capsys.readouterr().err == ""


def test_tune_reports_progress_and_its_result_shows_the_parameters(capsys, monkeypatch):
    pytest.importorskip("optuna")
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    r = fvsc.tune(None, "pd", {"controllers.pd.kp[0]": (3000.0, 4000.0)}, case="paper_fig", seeds=1, trials=2,
                  progress=True)
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("tune: 2/2 trials, ")
    assert "params={'controllers.pd.kp[0]': " in repr(r), repr(r)
