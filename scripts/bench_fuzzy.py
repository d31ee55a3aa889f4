#!/usr/bin/env python3
"""Time the fvsc-core fuzzy engine against pyfuzzylite and scikit-fuzzy in one run; print ratios.

  python3 scripts/bench_fuzzy.py

Ours: `cargo bench --bench fuzzy` (criterion medians). Peers: timeit medians of one crisp
evaluation of the same systems (built by scripts/gen_fuzzy_fixtures.py's builders): the
49-rule Mamdani table (Max-Min, centroid; fuzzylite's midpoint rule at 100 samples, its
default, and at 1000; scikit-fuzzy's ControlSystem on a 201-point universe), the 9-rule
zero-order Sugeno system (fuzzylite) and the Gaussian FBF (fuzzylite; numpy + skfuzzy.gaussmf).
"""
import json
import pathlib
import statistics
import subprocess
import sys
import timeit

import numpy as np
import skfuzzy as fuzz

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import gen_fuzzy_fixtures as g  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def median_ns(f, n):
    return statistics.median(timeit.repeat(f, number=n, repeat=5)) / n * 1e9


def ours():
    subprocess.run(["cargo", "bench", "--bench", "fuzzy", "--", "--noplot"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    out = {}
    for d in (ROOT / "target/criterion/fuzzy").iterdir():
        est = d / "new/estimates.json"
        if est.exists():
            out[d.name] = json.loads(est.read_text())["median"]["point_estimate"]
    return out


def main():
    x = (0.37, -0.21)
    g.RESOLUTION = 100
    fl100 = g.fl_fsmc("Minimum", "Maximum", "centroid")
    g.RESOLUTION = 1000
    fl1000 = g.fl_fsmc("Minimum", "Maximum", "centroid")
    sim = g.sk_ctrl_system("centroid")

    def sk():
        sim.input["s"] = x[0]
        sim.input["ds"] = x[1]
        sim.compute()

    sug = g.sugeno_engine(0, "WeightedAverage")
    fbf = g.sugeno_engine(0, "WeightedAverage", conj="AlgebraicProduct")
    theta = np.array([c for row in g.CONSTS for c in row])

    def fbf_numpy():
        p = np.array([fuzz.gaussmf(np.array([x[0]]), g.GAUSS[i][0], g.GAUSS[i][1])[0] * fuzz.gaussmf(np.array([x[1]]), g.GAUSS[j][0], g.GAUSS[j][1])[0]
                      for i in range(3) for j in range(3)])
        return float(theta @ (p / p.sum()))

    peers = {
        "fl100": median_ns(lambda: g.fl_eval(fl100, x), 200),
        "fl1000": median_ns(lambda: g.fl_eval(fl1000, x), 50),
        "sk": median_ns(sk, 50),
        "sug": median_ns(lambda: g.fl_eval(sug, x), 2000),
        "fbf_fl": median_ns(lambda: g.fl_eval(fbf, x), 2000),
        "fbf_np": median_ns(fbf_numpy, 2000),
    }
    o = ours()
    rows = [
        ("Mamdani 49 rules, centroid", "mamdani49_exact_centroid", "exact", "pyfuzzylite (midpoint 100)", peers["fl100"]),
        ("Mamdani 49 rules, centroid", "mamdani49_exact_centroid", "exact", "pyfuzzylite (midpoint 1000)", peers["fl1000"]),
        ("Mamdani 49 rules, centroid", "mamdani49_exact_centroid", "exact", "scikit-fuzzy ControlSystem (201 pts)", peers["sk"]),
        ("Mamdani 49 rules, centroid", "mamdani49_midpoint100_centroid", "midpoint 100", "pyfuzzylite (midpoint 100)", peers["fl100"]),
        ("Sugeno 9 rules, weighted average", "sugeno9_weighted_average", "", "pyfuzzylite", peers["sug"]),
        ("Gaussian FBF, 2 inputs, 9 rules", "fbf_gaussian_2in_9rules", "", "pyfuzzylite", peers["fbf_fl"]),
        ("Gaussian FBF, 2 inputs, 9 rules", "fbf_gaussian_2in_9rules", "", "numpy + skfuzzy.gaussmf", peers["fbf_np"]),
    ]
    print("| system | fvsc-core (ns) | mode | peer | peer (ns) | peer / fvsc |")
    print("| --- | ---: | --- | --- | ---: | ---: |")
    for name, key, mode, peer, p in rows:
        print(f"| {name} | {o[key]:.0f} | {mode} | {peer} | {p:.0f} | {p / o[key]:.0f}x |")
    print(f"\nalso: exact bisector {o['mamdani49_exact_bisector']:.0f} ns, exact centroid f32 {o['mamdani49_exact_centroid_f32']:.0f} ns, "
          f"SISO 7-term triangular FBF {o['fbf_triangular_1in_7rules']:.0f} ns")


if __name__ == "__main__":
    main()
