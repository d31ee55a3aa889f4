"""fvsc.pil: the controller on the emulated Cortex-M4F (QEMU mps2-an386) closes the loop with
the host's plant; the board's loop equals the host's f32 loop bit for bit; bad arguments and a
missing QEMU are typed errors. Builds the firmware itself (cargo, thumbv7em-none-eabihf) and
needs qemu-system-arm (the test command installs both); fails, never skips, without them."""
from __future__ import annotations

import os
import pickle
import subprocess

import numpy as np
import pytest

import fvsc

from conftest import build_firmware

@pytest.fixture(scope="module")
def firmware():
    return build_firmware()


def test_the_board_closes_the_loop_bit_for_bit_with_the_host_f32_law(firmware):
    board = fvsc.pil("paper_fig", "pd_fvsc", duration=0.3, firmware=firmware)
    host = fvsc.pil("paper_fig", "pd_fvsc", duration=0.3, on="host_f32")
    assert board.q.shape == (301, 3)
    for name in ("q", "qd", "tau", "error"):
        assert np.array_equal(getattr(board, name), getattr(host, name)), name
    m = board.metrics()
    assert m["rms_error"].shape == (3,) and np.isfinite(m["rms_error"]).all()
    back = pickle.loads(pickle.dumps(board))
    assert np.array_equal(back.q, board.q) and back.provenance is None


def test_bad_pil_arguments_are_typed_errors(firmware, tmp_path):
    with pytest.raises(fvsc.PilError, match="pd_gravity.law"):
        fvsc.pil("paper_fig", "pd_gravity", duration=0.1, on="host_f32")
    with pytest.raises(fvsc.FvscError, match="on"):
        fvsc.pil("paper_fig", "pd_fvsc", duration=0.1, on="gpu")
    with pytest.raises(fvsc.FvscError, match="firmware"):
        os.environ.pop("FVSC_FIRMWARE", None)
        fvsc.pil("paper_fig", "pd_fvsc", duration=0.1)
    with pytest.raises(fvsc.PilError, match="not a file"):
        fvsc.pil("paper_fig", "pd_fvsc", duration=0.1, firmware=str(tmp_path / "none.elf"))
    with pytest.raises(fvsc.PilError, match="cannot start"):
        fvsc.pil("paper_fig", "pd_fvsc", duration=0.1, firmware=firmware, qemu=str(tmp_path / "no-qemu"))
    with pytest.raises(fvsc.FvscError, match="timeout"):
        fvsc.pil("paper_fig", "pd_fvsc", duration=0.1, firmware=firmware, timeout=-1.0)
    with pytest.raises(fvsc.FvscError, match="nope"):
        fvsc.pil("nope", "pd_fvsc", duration=0.1, on="host_f32")
    assert issubclass(fvsc.PilError, ValueError)


def _qemus(firmware):
    """Live QEMU processes running `firmware`."""
    out = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                cmd = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
            except OSError:
                continue
            if cmd and cmd[0].endswith(b"qemu-system-arm") and firmware.encode() in cmd:
                out.append(int(pid))
    return out


def test_ctrl_c_stops_a_pil_run_and_its_qemu(firmware):
    import signal
    import sys
    import time

    script = f"""
import signal
signal.signal(signal.SIGINT, signal.default_int_handler)
import fvsc
print("ready", flush=True)
try:
    fvsc.pil("paper_fig", "pd_fvsc", duration=200.0, firmware={firmware!r})
    print("finished")
except KeyboardInterrupt:
    print("interrupted", flush=True)
"""
    before = set(_qemus(firmware))
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        deadline = time.time() + 30
        while not set(_qemus(firmware)) - before and time.time() < deadline:
            time.sleep(0.05)
        assert set(_qemus(firmware)) - before, "QEMU never started"
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert "interrupted" in out and "Panic" not in err, out + err
    deadline = time.time() + 10
    while set(_qemus(firmware)) - before and time.time() < deadline:
        time.sleep(0.05)
    assert not set(_qemus(firmware)) - before, "QEMU outlived the interrupted run"
