"""`python -m fvsc reproduce` runs the Rust scenarios, prints the table and draws the figure."""
import json
import subprocess
import sys


def test_reproduce_writes_the_table_and_the_figure(tmp_path):
    png, js = tmp_path / "fig.png", tmp_path / "table.json"
    out = subprocess.run([sys.executable, "-m", "fvsc", "reproduce", "--plot", str(png), "--json", str(js)],
                         capture_output=True, text=True, check=True, cwd=tmp_path)
    assert "scenario sine_noise" in out.stdout and "pd_fvsc" in out.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 50_000
    table = json.loads(js.read_text())
    for scenario in ("sine", "sine_noise"):
        cells = table["scenarios"][scenario]["cells"]
        assert list(cells) == ["pd", "pd_fvsc", "pd_fvsc_serial", "smc_sign", "smc_sat", "fuzzy_smc"]
        assert max(cells["pd_fvsc"]["overshoot_pct"]) <= 1.0
        for key in ("overshoot_pct", "rms_error", "max_abs_error", "iae", "chattering", "rms_torque"):
            assert len(cells["pd"][key]) == 3
