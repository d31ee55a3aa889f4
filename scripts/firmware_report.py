#!/usr/bin/env python3
"""Size and cost of the processor-in-the-loop firmware (firmware/), against its budgets.

  python3 scripts/firmware_report.py                 # prints the report (Markdown)
  python3 scripts/firmware_report.py --out docs/firmware.md
  python3 scripts/firmware_report.py --check docs/embedding.md

Builds both firmware images (release: the proposed controller only, and `--features
fuzzy_smc` with the 49-rule fuzzy SMC too), reads their sections with llvm-size (rustup's
llvm-tools), and runs each law through the loop with the `fvsc pil` CLI ($FVSC_CLI, else
target/ci/fvsc, else target/release/fvsc) under QEMU's single-step execution trace (`-singlestep
-d exec,nochain`: one line per executed instruction). Between the calls to the marker functions
fvsc_step_begin and fvsc_step_end it counts each control step's instructions exactly, and
estimates its cycles from the Cortex-M4 Technical Reference Manual's cycle counts (ARM DDI 0439,
table 3-1; the FPU's, table 7-1), zero-wait-state memory and a pipeline refill of 2 cycles per
taken branch, without register-dependency stalls: an estimate, not a measurement (QEMU counts
instructions, not cycles). Times are at 168 MHz (an STM32F4-class Cortex-M4F) against the 1 ms
control period, worst step over the run.

Budgets: flash <= 20 KiB with the proposed controller, <= 32 KiB with the fuzzy SMC too; worst
step <= 100 % of the period. `--check` fails when a budget is missed, or when the page's block
between `<!-- firmware:begin -->` and `<!-- firmware:end -->` differs from what this prints
(only when the toolchain line is the committed one: other compilers give other code).
"""
import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
FW = ROOT / "firmware"
BUILDS = {
    "proposed controller only": ([], FW / "target"),
    "with the 49-rule fuzzy SMC": (["--features", "fuzzy_smc", "--target-dir", "target/fuzzy_smc"],
                                   FW / "target/fuzzy_smc"),
}
BUDGET_KIB = {"proposed controller only": 20, "with the 49-rule fuzzy SMC": 32}
CLOCK_HZ = 168e6
PERIOD_S = 1e-3
STEPS_S = 0.1   # traced run length (100 control steps): the trace is ~70 bytes per instruction
BEGIN, END = "<!-- firmware:begin -->", "<!-- firmware:end -->"
FSMC = """
[controllers.fuzzy_smc]
law = "fuzzy_sliding_mode"
lambda = 15.0
k = [150.0, 250.0, 60.0]
phi_s = 0.05
phi_ds = 2.0
equivalent = false
torque_limit = [300.0, 400.0, 200.0]
"""


def llvm_tool(name):
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout.strip()
    host = next(l.split()[1] for l in subprocess.run(["rustc", "-vV"], capture_output=True, text=True,
                                                     check=True).stdout.splitlines() if l.startswith("host:"))
    return str(pathlib.Path(sysroot) / "lib/rustlib" / host / "bin" / name)


def cli():
    for p in (os.environ.get("FVSC_CLI"), ROOT / "target/ci/fvsc", ROOT / "target/release/fvsc"):
        if p and pathlib.Path(p).is_file():
            return str(p)
    sys.exit("no fvsc CLI: cargo build --profile ci --bin fvsc (or set FVSC_CLI)")


def build(args, target):
    env = {k: v for k, v in os.environ.items()
           if k not in ("CARGO_TARGET_DIR", "RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS", "CARGO_BUILD_TARGET")}
    subprocess.run(["cargo", "build", "--release", "--quiet"] + args, cwd=FW, check=True, env=env)
    return target / "thumbv7em-none-eabihf/release/fvsc-firmware"


def sizes(elf):
    out = {}
    for line in subprocess.run([llvm_tool("llvm-size"), "-A", str(elf)], capture_output=True, text=True,
                               check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith("."):
            out[parts[0]] = int(parts[1])
    flash = sum(out.get(s, 0) for s in (".vector_table", ".text", ".rodata", ".data"))
    ram = out.get(".data", 0) + out.get(".bss", 0) + out.get(".uninit", 0)
    return flash, ram, out


def disassembly(elf):
    """Address -> (mnemonic, operands, size in bytes)."""
    lines = subprocess.run([llvm_tool("llvm-objdump"), "-d", "--no-show-raw-insn", str(elf)], capture_output=True,
                           text=True, check=True).stdout.splitlines()
    rows = []
    pat = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
    for line in lines:
        m = pat.match(line)
        if m:
            rows.append((int(m.group(1), 16), m.group(2), m.group(3)))
    out = {}
    for (a, mn, ops), nxt in zip(rows, rows[1:] + [(rows[-1][0] + 2, "", "")]):
        out[a] = (mn, ops, max(2, min(4, nxt[0] - a)))
    return out


BRANCHES = ("b", "bl", "bx", "blx", "cbz", "cbnz")
CONDS = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al")


def words(ops):
    """Words a register list moves (d registers count two)."""
    inside = ops[ops.find("{") + 1:ops.find("}")] if "{" in ops else ""
    n = 0
    for r in (x.strip() for x in inside.split(",") if x.strip()):
        n += 2 if r.startswith("d") else 1
    return max(n, 1)


def cycles(mn, ops, taken):
    """Cycles of one instruction (TRM tables 3-1 and 7-1; see the module docs)."""
    m = mn.split(".")[0]
    refill = 2
    base = m
    for c in CONDS:
        if m.endswith(c) and m[: -len(c)] in BRANCHES + ("b",):
            base = m[: -len(c)]
    if base in BRANCHES:
        return 1 + (refill if taken else 0)
    if m in ("tbb", "tbh"):
        return 2 + refill
    if m.startswith(("vdiv", "vsqrt")):
        return 14
    if m.startswith(("vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms")):
        return 3
    if m.startswith(("vldm", "vstm", "vpush", "vpop")):
        return 1 + words(ops)
    if m.startswith(("vldr", "vstr")):
        return 2
    if m.startswith(("ldm", "stm", "push", "pop")):
        return 1 + words(ops) + (refill if "pc" in ops else 0)
    if m.startswith(("ldrd", "strd")):
        return 3
    if m.startswith(("ldr", "str")):
        return 2 + (refill if ops.startswith("pc") else 0)
    if m in ("sdiv", "udiv"):
        return 12
    return 1


def traced_steps(elf, scenario, controller, exe):
    """(instructions, estimated cycles) of every control step of a traced PIL run."""
    syms = {}
    for line in subprocess.run([llvm_tool("llvm-nm"), str(elf)], capture_output=True, text=True,
                               check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] in ("fvsc_step_begin", "fvsc_step_end"):
            syms[parts[2]] = int(parts[0], 16) & ~1
    dis = disassembly(elf)
    begin, end = syms["fvsc_step_begin"], syms["fvsc_step_end"]
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "trace.log"
        r = subprocess.run([exe, "pil", "--scenario", scenario, "--controller", controller, "--duration",
                            str(STEPS_S), "--firmware", str(elf), "--trace", str(log), "--timeout", "120"],
                           capture_output=True, text=True, timeout=1800)
        if r.returncode != 0:
            sys.exit(f"fvsc pil failed: {r.stderr}")
        state = re.search(r"controller state (\d+) bytes", r.stdout)
        pc_re = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
        out, pcs, inside = [], [], False
        with open(log) as f:
            for line in f:
                m = pc_re.match(line)
                if not m:
                    continue
                pc = int(m.group(1), 16)
                if pc == begin:
                    inside, pcs = True, []
                elif inside and pc == end:
                    inside = False
                    body = [p for p in pcs if not (begin <= p < end)]
                    cyc = 0
                    for a, b in zip(pcs, pcs[1:] + [end]):
                        if begin <= a < end:
                            continue
                        mn, ops, size = dis.get(a, ("?", "", 2))
                        cyc += cycles(mn, ops, b != a + size)
                    out.append((len(body), cyc))
                elif inside:
                    pcs.append(pc)
    return out, int(state.group(1)) if state else None


def report():
    exe = cli()
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    text = fvsc_scenario()
    lines = [f"Toolchain: {rustc}; target thumbv7em-none-eabihf, `opt-level = \"s\"`, LTO; QEMU mps2-an386 "
             f"(Cortex-M4F). `paper_fig`, 3 joints, {int(STEPS_S * 1000)} control steps through the loop; times at "
             f"{CLOCK_HZ / 1e6:.0f} MHz against the {PERIOD_S * 1e3:.0f} ms period (cycles estimated from the "
             "TRM's tables, instructions exact).", "",
             "| firmware | law | flash (budget) | static RAM | controller state | instructions per step: median / worst "
             "| est. cycles per step: median / worst | worst step, share of the period |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        scen = pathlib.Path(tmp) / "pil.toml"
        scen.write_text(text + FSMC)
        for label, (args, target) in BUILDS.items():
            elf = build(args, target)
            flash, ram, _ = sizes(elf)
            budget = BUDGET_KIB[label]
            ok &= flash <= budget * 1024
            laws = ["pd_fvsc"] + (["fuzzy_smc"] if "fuzzy" in label else [])
            for law in laws:
                steps, state = traced_steps(elf, str(scen), law, exe)
                if not steps:
                    sys.exit("no controller step found in the trace")
                ins = [s[0] for s in steps]
                cyc = [s[1] for s in steps]
                share = max(cyc) / CLOCK_HZ / PERIOD_S * 100
                ok &= share <= 100
                lines.append(
                    f"| {label} | `{law}` | {flash} B = {flash / 1024:.1f} KiB (≤ {budget} KiB: "
                    f"{'met' if flash <= budget * 1024 else 'MISSED'}) | {ram} B | {state} B | "
                    f"{statistics.median(ins):.0f} / {max(ins)} | {statistics.median(cyc):.0f} / {max(cyc)} | "
                    f"{max(cyc) / CLOCK_HZ * 1e6:.1f} µs = {share:.2f} % |")
    lines += ["", "(`python3 scripts/firmware_report.py`)"]
    return "\n".join(lines), ok, rustc


def fvsc_scenario():
    return (ROOT / "crates/fvsc-sim/scenarios/paper.toml").read_text()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out")
    ap.add_argument("--check", metavar="PAGE")
    args = ap.parse_args()
    text, ok, rustc = report()
    print(text)
    if args.out:
        pathlib.Path(args.out).write_text(text + "\n")
    if not ok:
        sys.exit("a firmware budget is missed (see the table)")
    if args.check:
        readme = open(args.check).read()
        inside = readme.split(BEGIN, 1)[1].split(END, 1)[0].strip() if BEGIN in readme else ""
        if rustc not in inside:
            print(f"(the README's firmware block is for another toolchain than {rustc}: numbers not compared)")
        elif inside != text.strip():
            sys.exit(f"{args.check}'s firmware block is stale: run python3 scripts/firmware_report.py and paste it "
                     "between the markers")


if __name__ == "__main__":
    main()
