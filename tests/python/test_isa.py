"""FVSC_ISA, the instruction set of a whole process, set from outside: a bad value is refused
by name (at import and by the command line), and every instruction set this CPU has computes
the same bits: a study's rows (runs on one plant share SIMD lanes where there is a lane
kernel, on AVX-512) and a run file, written under one and rerun under another."""
import json
import os
import subprocess
import sys

import pytest

import fvsc

ISAS = ["portable", "avx2", "avx512"]


def _python(code, isa, *args):
    env = dict(os.environ, FVSC_ISA=isa)
    return subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, timeout=600)


def _available():
    have = []
    for isa in ISAS:
        run = _python("import fvsc; print(fvsc.isa())", isa)
        if run.returncode == 0:
            assert run.stdout.strip() == isa
            have.append(isa)
        else:
            assert "this CPU lacks" in run.stderr, run.stderr
    return have


AVAILABLE = _available()


def test_the_default_is_the_fastest_and_every_cpu_has_portable():
    assert "portable" in AVAILABLE
    assert _python("import fvsc; print(fvsc.isa())", "best").stdout.strip() == AVAILABLE[-1]
    assert fvsc.isa() in AVAILABLE


def test_a_bad_value_is_refused_by_name_at_import_and_by_the_command_line(tmp_path):
    run = _python("import fvsc", "avx9")
    assert run.returncode != 0
    assert 'FvscError: FVSC_ISA = "avx9": expected portable, avx2, avx512 or best' in run.stderr, run.stderr
    cli = os.environ.get("FVSC_CLI")
    if cli:
        out = subprocess.run([cli, "reproduce"], env=dict(os.environ, FVSC_ISA="neon"), cwd=tmp_path,
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 2
        assert 'fvsc: FVSC_ISA = "neon": expected portable, avx2, avx512 or best' in out.stderr


STUDY = """
import json
from fvsc.study import Study
# 12 noise seeds of two laws on the paper's plant: runs on one plant, so they share lanes
s = Study(None, [{"path": "controllers.pd_fvsc.lambda", "values": [10.0, 15.0]}], runs=6, seed=4,
          cases=["paper_fig_noise"], controllers=["pd", "pd_fvsc"])
print(json.dumps(s.rows()))
"""


def test_study_rows_are_the_same_bits_on_every_instruction_set():
    rows = {}
    for isa in AVAILABLE:
        run = _python(STUDY, isa)
        assert run.returncode == 0, run.stderr
        rows[isa] = run.stdout   # floats as repr: equal text is equal bits
    first = rows[AVAILABLE[0]]
    assert len(json.loads(first)) == 24
    for isa in AVAILABLE[1:]:
        assert rows[isa] == first, f"{isa} differs from {AVAILABLE[0]}"


WRITE = """
import sys
import fvsc
from fvsc import control, disturbance, reference
law = control.PDFuzzyVSC(kp=[900, 1600, 700, 50, 50, 30], kv=[60, 90, 40, 5, 5, 3], lambda_=15,
                         gamma=[4000, 8000, 3000, 50, 50, 50], estimator_phi=0.5, theta_bound=200)
res = fvsc.simulate(fvsc.Robot.puma560(), law, reference.Sine(0.3, 0.5), duration=1.0, control_dt=1e-3,
                    disturbance=disturbance.BandLimitedWhiteNoise(relative=0.4), seed=2)
res.to_parquet(sys.argv[1])
"""

RERUN = """
import sys
import numpy as np
import fvsc
old = fvsc.read_result(sys.argv[1])
new = fvsc.rerun(sys.argv[1])
for name in ("t", "q", "qd", "tau", "error"):
    a, b = getattr(old, name), getattr(new, name)
    assert a.shape == b.shape and (a.view(np.uint64) == b.view(np.uint64)).all(), name
print("same bits")
"""


def test_a_run_file_written_under_one_instruction_set_reruns_bit_for_bit_under_another(tmp_path):
    path = str(tmp_path / "run.parquet")
    write = _python(WRITE, AVAILABLE[-1], path)
    assert write.returncode == 0, write.stderr
    for isa in AVAILABLE:
        rerun = _python(RERUN, isa, path)
        assert rerun.returncode == 0 and rerun.stdout.strip() == "same bits", (isa, rerun.stderr)
