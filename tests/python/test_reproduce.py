"""`python -m fvsc reproduce` runs the Rust scenarios, prints the table and draws the figure."""
import json
import subprocess
import sys

import fvsc

CONTROLLERS = ["pd", "pd_gravity", "computed_torque", "pd_smc", "pd_smc_fl", "pd_fvsc", "pd_fvsc_serial", "afsmc_eq60",
               "eq54"]


def test_reproduce_writes_the_table_and_the_figure(tmp_path):
    png, js = tmp_path / "fig.png", tmp_path / "table.json"
    out = subprocess.run([sys.executable, "-m", "fvsc", "reproduce", "--plot", str(png), "--json", str(js)],
                         capture_output=True, text=True, check=True, cwd=tmp_path)
    assert "scenario paper_fig_noise" in out.stdout and "scenario regulation" in out.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 30_000
    table = json.loads(js.read_text())
    assert list(table["scenarios"]) == list(fvsc._fvsc.PAPER_CASES)
    for case in fvsc._fvsc.PAPER_CASES:
        cells = table["scenarios"][case]["cells"]
        assert list(cells) == CONTROLLERS == list(fvsc._fvsc.PAPER_CONTROLLERS)
        if case == "paper_fig_noise_real":
            # Through the realistic loop the scenario's gains limit-cycle (README, "The realistic
            # loop"): the paper's "0 % overshoot" does not hold there.
            assert max(cells["pd_fvsc"]["trough_overshoot_pct"]) > 1.0
        elif case.startswith("paper_fig"):
            assert max(cells["pd_fvsc"]["crest_overshoot_pct"]) <= 1.0
            assert max(cells["pd_fvsc"]["trough_overshoot_pct"]) <= 1.0
        else:
            assert cells["pd"]["crest_overshoot_pct"] == [None] * 3  # steps: classical overshoot
            assert all(t is not None for t in cells["pd"]["settling_time"])
        for key in ("overshoot_pct", "rms_error", "max_abs_error", "iae", "chattering", "rms_torque", "bias"):
            assert len(cells["pd"][key]) == 3


def test_stiffness_sweep_from_python_equals_the_cli(tmp_path):
    out = subprocess.run([sys.executable, "-m", "fvsc", "reproduce", "--stiffness"], capture_output=True, text=True,
                         check=True, cwd=tmp_path).stdout
    report = fvsc.reproduce(stiffness=True)
    assert out.rstrip("\n") == str(report)
    cells = report.table["scenarios"]["paper_fig"]["cells"]
    assert list(cells) == ["pd", "pd_half_w", "pd_quarter_w", "pd_fvsc", "pd_fvsc_half_w", "pd_fvsc_quarter_w"]
    # Softer PD, deeper sag below the troughs of joint 2.
    troughs = [cells[k]["trough_overshoot_pct"][1] for k in ("pd", "pd_half_w", "pd_quarter_w")]
    assert troughs == sorted(troughs) and troughs[2] > 18.0
