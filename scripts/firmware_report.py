#!/usr/bin/env python3
"""Size and cost of the firmware example (firmware/), printed as a Markdown list.

  python3 scripts/firmware_report.py

Builds firmware/ (release), reads section sizes with llvm-size (rustup's llvm-tools), and
counts the instructions of every controller step exactly: QEMU runs it with `-singlestep -d
exec,nochain`, which logs one line per executed instruction, and the script counts the lines
between the calls to the marker functions fvsc_step_begin and fvsc_step_end (the markers' own
instructions excluded).
"""
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
FW = ROOT / "firmware"
ELF = FW / "target/thumbv7em-none-eabihf/release/fvsc-firmware"
QEMU = ["qemu-system-arm", "-cpu", "cortex-m4", "-machine", "mps2-an386", "-nographic",
        "-semihosting-config", "enable=on,target=native", "-monitor", "none", "-serial", "none"]


def llvm_tool(name):
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout.strip()
    host = next(l.split()[1] for l in subprocess.run(["rustc", "-vV"], capture_output=True, text=True, check=True).stdout.splitlines() if l.startswith("host:"))
    return str(pathlib.Path(sysroot) / "lib/rustlib" / host / "bin" / name)


def main():
    subprocess.run(["cargo", "build", "--release"], cwd=FW, check=True)
    sizes = {}
    for line in subprocess.run([llvm_tool("llvm-size"), "-A", str(ELF)], capture_output=True, text=True, check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith("."):
            sizes[parts[0]] = int(parts[1])
    flash = sizes.get(".vector_table", 0) + sizes.get(".text", 0) + sizes.get(".rodata", 0) + sizes.get(".data", 0)
    ram = sizes.get(".data", 0) + sizes.get(".bss", 0) + sizes.get(".uninit", 0)
    syms = {}
    for line in subprocess.run([llvm_tool("llvm-nm"), str(ELF)], capture_output=True, text=True, check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] in ("fvsc_step_begin", "fvsc_step_end"):
            syms[parts[2]] = int(parts[0], 16) & ~1
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "trace.log"
        out = subprocess.run(QEMU + ["-singlestep", "-d", "exec,nochain", "-D", str(log), "-kernel", str(ELF)],
                             capture_output=True, text=True, timeout=600)
        state_bytes = re.search(r"controller state (\d+) bytes", out.stdout)
        counts, inside, n, marker = [], False, 0, 0
        pc_re = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
        begin, end = syms["fvsc_step_begin"], syms["fvsc_step_end"]
        with open(log) as f:
            for line in f:
                m = pc_re.match(line)
                if not m:
                    continue
                pc = int(m.group(1), 16)
                if pc == begin:
                    inside, n, marker = True, 0, 0
                    continue
                if inside:
                    if pc == end:
                        counts.append(n - marker)
                        inside = False
                    elif begin <= pc < end:
                        marker += 1
                        n += 1
                    else:
                        n += 1
    if not counts:
        sys.exit("no controller step found in the trace")
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    print(f"- toolchain: {rustc}; target thumbv7em-none-eabihf; QEMU mps2-an386 (Cortex-M4F)")
    print(f"- flash (.vector_table + .text + .rodata + .data): {flash} bytes = {flash / 1024:.1f} KiB "
          f"(.text {sizes.get('.text', 0)}, .rodata {sizes.get('.rodata', 0)} of which the recorded inputs are 14400)")
    print(f"- static RAM (.data + .bss): {ram} bytes (the controller lives on the stack)")
    print(f"- size_of controller state: {state_bytes.group(1) if state_bytes else '?'} bytes")
    print(f"- instructions per 6-joint step over {len(counts)} steps: median {statistics.median(counts):.0f}, "
          f"min {min(counts)}, max {max(counts)} (the steps' first instruction to the last, markers excluded)")


if __name__ == "__main__":
    main()
