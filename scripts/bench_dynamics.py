#!/usr/bin/env python3
"""Time puma-dyn against Pinocchio in one run and print the ratios (a Markdown table).

  python3 scripts/bench_dynamics.py            # criterion + Pinocchio from Python + C++
  python3 scripts/bench_dynamics.py --no-cpp   # skip the C++ build (about 2 minutes)

Ours: `cargo bench --bench dynamics` (criterion medians). Pinocchio/Python: timeit medians of
pin.* calls on the same URDF (mostly Python call overhead). Pinocchio/C++: scripts/cpp/
pinocchio_bench.cpp compiled with -O3 against the headers and libraries the `pin` wheel ships
(needs `pip install cmeel-eigen cmeel-urdfdom-headers` for the headers it leaves out).
"""
import argparse
import json
import pathlib
import platform
import statistics
import subprocess
import sys
import timeit

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[1]
URDF = ROOT / "crates/puma-dyn/data/puma560.urdf"
ALGOS = ["rnea", "crba", "aba", "forward_dynamics", "gravity", "forward_kinematics", "jacobian"]
# The algorithms a generated kernel runs (the others are the same code with or without one).
KERNEL_ALGOS = {"rnea", "crba", "aba", "gravity"}


def prefix():
    for p in sys.path:
        d = pathlib.Path(p) / "cmeel.prefix"
        if (d / "include/pinocchio").is_dir():
            return d
    return None


def build_cpp():
    p = prefix()
    if p is None:
        raise SystemExit("pin wheel headers not found")
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "cmeel-eigen", "cmeel-urdfdom-headers"], check=True)
    exe = ROOT / "target/pinocchio_bench"
    flags = ["-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
             "-DBOOST_FUSION_INVOKE_MAX_ARITY=12", "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "-DPINOCCHIO_WITH_URDFDOM",
             "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3", "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
             "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0"]
    inc = [f"-I{p}/include", f"-I{p}/include/eigen3", f"-I{p}/include/urdfdom_headers", f"-I{p}/include/urdfdom"]
    libs = [f"-L{p}/lib", "-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model", "-lboost_filesystem",
            "-lboost_serialization", f"-Wl,-rpath,{p}/lib"]
    cmd = ["g++", "-std=c++17", "-O3", "-DNDEBUG", *flags, *inc, str(ROOT / "scripts/cpp/pinocchio_bench.cpp"), "-o", str(exe), *libs]
    print("building the Pinocchio C++ bench (about 2 minutes)...", file=sys.stderr)
    subprocess.run(cmd, check=True)
    return exe


def cpp_times(exe, lock_from=None):
    args = [str(exe), str(URDF), "ee_link"] + ([str(lock_from)] if lock_from else [])
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return {line.split()[0]: float(line.split()[1]) for line in out.splitlines() if line.strip()}


def python_times(model):
    data = model.createData()
    rng = np.random.default_rng(0)
    q, v, a = (rng.uniform(-1, 1, model.nq) for _ in range(3))
    ee = model.getFrameId("ee_link")

    def fd():
        pin.crba(model, data, q)
        data.M[np.tril_indices(model.nv, -1)] = data.M.T[np.tril_indices(model.nv, -1)]
        nle = pin.nonLinearEffects(model, data, q, v)
        return np.linalg.solve(data.M, a - nle)

    calls = {
        "rnea": lambda: pin.rnea(model, data, q, v, a),
        "crba": lambda: pin.crba(model, data, q),
        "aba": lambda: pin.aba(model, data, q, v, a),
        "forward_dynamics": fd,
        "gravity": lambda: pin.computeGeneralizedGravity(model, data, q),
        "forward_kinematics": lambda: pin.framesForwardKinematics(model, data, q),
        "jacobian": lambda: pin.computeFrameJacobian(model, data, q, ee, pin.LOCAL_WORLD_ALIGNED),
    }
    out = {}
    for k, f in calls.items():
        n = 20000
        out[k] = statistics.median(timeit.repeat(f, number=n, repeat=7)) / n * 1e9
    return out


def criterion_times():
    subprocess.run(["cargo", "bench", "--bench", "dynamics", "--", "--noplot"], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    out = {}
    for group, n in (("puma560_6dof", 6), ("puma560_3dof", 3), ("puma560_6dof_generic", 6),
                     ("puma560_3dof_generic", 3)):
        out[group] = {}
        for a in ALGOS + ["coriolis_matrix"]:
            est = ROOT / f"target/criterion/{group}/{a}/{n}/new/estimates.json"
            out[group][a] = json.loads(est.read_text())["median"]["point_estimate"]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-cpp", action="store_true")
    args = ap.parse_args()
    exe = None if args.no_cpp else build_cpp()
    ours = criterion_times()
    full = pin.buildModelFromUrdf(str(URDF))
    reduced = pin.buildReducedModel(full, [4, 5, 6], pin.neutral(full))
    rows = []
    for group, model, lock in (("puma560_6dof", full, None), ("puma560_3dof", reduced, 4)):
        py = python_times(model)
        cpp = cpp_times(exe, lock) if exe else {}
        for a in ALGOS:
            o, g = ours[group][a], ours[group + "_generic"][a]
            c = cpp.get(a)
            rows.append((group, a, o if a in KERNEL_ALGOS else None, g, c, py[a]))
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}, pinocchio {pin.__version__}")
    print()
    print("| model | algorithm | generated (ns) | generic (ns) | Pinocchio C++ (ns) | generated / C++ "
          "| generic / C++ | Pinocchio Python (ns) |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for m, a, o, g, c, p in rows:
        cs = f"{c:.0f}" if c else "-"
        gr = f"{o / c:.2f}x" if (c and o) else "-"
        os_ = f"{o:.0f}" if o else "-"
        print(f"| {m} | {a} | {os_} | {g:.0f} | {cs} | {gr} | {g / c:.2f}x | {p:.0f} |" if c else
              f"| {m} | {a} | {os_} | {g:.0f} | - | - | - | {p:.0f} |")
    print()
    print(f"coriolis_matrix (ours only, generic): 6 dof {ours['puma560_6dof_generic']['coriolis_matrix']:.0f} ns, "
          f"3 dof {ours['puma560_3dof_generic']['coriolis_matrix']:.0f} ns")


if __name__ == "__main__":
    main()
