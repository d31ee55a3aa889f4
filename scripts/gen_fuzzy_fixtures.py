#!/usr/bin/env python3
"""Fuzzy-engine reference fixtures from the peers: pyfuzzylite and scikit-fuzzy.

Writes tests/fixtures/fuzzy/{fsmc49,sugeno,fbf}.json. With --check, writes nothing and fails
unless the committed numbers are what the installed peers compute (1e-12 relative).

Systems (the Rust tests build the same ones in code):
  fsmc49  2 inputs (s, ds) x 7 triangles, 49 rules (the fuzzy sliding-mode table), 1 output of
          7 triangles; every operator set of the paper x centroid/bisector/mom/som/lom.
          pyfuzzylite: midpoint rule at RESOLUTION; scikit-fuzzy: ControlSystem (Max-Min only,
          its implication is fixed to clipping) and skfuzzy.defuzz on a GRID-point universe.
  sugeno  2 inputs x 3 Gaussians, 9 rules; zero order (constants) and first order (linear),
          weighted average and weighted sum (pyfuzzylite; scikit-fuzzy has no Sugeno).
  fbf     eq. 45: Gaussian fuzzy basis functions, 2 inputs, 9 rules, theta fixed: pyfuzzylite
          (product AND, weighted average) and numpy with skfuzzy.gaussmf.

pyfuzzylite compares with an absolute tolerance (lib.abs_tolerance, 1e-5 by default) in its
terms and rule activation; it is set to 0 here so that its answers are the exact-arithmetic
ones the Rust midpoint mode reproduces.
"""
import json
import pathlib
import sys

import numpy as np
import fuzzylite as fl
import skfuzzy as fuzz
from skfuzzy import control as ctrl

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from fixture_check import emit  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESOLUTION = 1000
GRID = 201
NAMES = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]
PEAKS = [-1.0 + k / 3.0 for k in range(7)]
HALF = 1.0 / 3.0
fl.lib.abs_tolerance = 0.0

OPERATOR_SETS = {  # name: (implication, aggregation) -- the reading documented in norm.rs
    "MaxMin": ("Minimum", "Maximum"),
    "SumMin": ("Minimum", "UnboundedSum"),
    "MaxBoundedProduct": ("BoundedDifference", "Maximum"),
    "MaxDrasticProduct": ("DrasticProduct", "Maximum"),
    "MaxBoundedSum": ("Minimum", "BoundedSum"),
    "MaxAlgebraicSum": ("Minimum", "AlgebraicSum"),
}
DEFUZZ = {"centroid": "Centroid", "bisector": "Bisector", "mom": "MeanOfMaximum", "som": "SmallestOfMaximum", "lom": "LargestOfMaximum"}


def rule_table():
    """Consequent index for s term i, ds term j: u = -(s + ds), saturated."""
    return [[int(np.clip(6 - (i + j - 3), 0, 6)) for j in range(7)] for i in range(7)]


def inputs(seed):
    g = np.linspace(-1.0, 1.0, 7)
    pts = [(float(a), float(b)) for a in g for b in g]
    rng = np.random.default_rng(seed)
    pts += [tuple(float(v) for v in rng.uniform(-1.1, 1.1, 2)) for _ in range(30)]
    return pts


def tri(peak):
    return (peak - HALF, peak, peak + HALF)


def fl_fsmc(implication, aggregation, defuzz):
    e = fl.Engine(name="fsmc49")
    for name in ("s", "ds"):
        v = fl.InputVariable(name=name, minimum=-1.0, maximum=1.0)
        v.terms = [fl.Triangle(n, *tri(p)) for n, p in zip(NAMES, PEAKS)]
        e.input_variables.append(v)
    u = fl.OutputVariable(name="u", minimum=-1.0, maximum=1.0, default_value=float("nan"))
    u.terms = [fl.Triangle(n, *tri(p)) for n, p in zip(NAMES, PEAKS)]
    u.aggregation = getattr(fl, aggregation)()
    u.defuzzifier = getattr(fl, DEFUZZ[defuzz])(RESOLUTION)
    e.output_variables.append(u)
    rb = fl.RuleBlock(conjunction=fl.Minimum(), disjunction=fl.Maximum(), implication=getattr(fl, implication)(), activation=fl.General())
    table = rule_table()
    for i in range(7):
        for j in range(7):
            rb.rules.append(fl.Rule.create(f"if s is {NAMES[i]} and ds is {NAMES[j]} then u is {NAMES[table[i][j]]}", e))
    e.rule_blocks.append(rb)
    return e


def fl_eval(e, x):
    """Outputs, or None where fuzzylite divides by a zero area (nothing fired inside the universe)."""
    for v, xi in zip(e.input_variables, x):
        v.value = xi
    try:
        e.process()
    except ZeroDivisionError:
        return [None for _ in e.output_variables]
    return [None if o.value != o.value else float(o.value) for o in e.output_variables]


def sk_ctrl_system(defuzz):
    uni = np.linspace(-1.0, 1.0, GRID)
    s = ctrl.Antecedent(uni, "s")
    ds = ctrl.Antecedent(uni, "ds")
    u = ctrl.Consequent(uni, "u", defuzzify_method=defuzz)
    for var in (s, ds, u):
        for n, p in zip(NAMES, PEAKS):
            var[n] = fuzz.trimf(var.universe, list(tri(p)))
    table = rule_table()
    rules = [ctrl.Rule(s[NAMES[i]] & ds[NAMES[j]], u[NAMES[table[i][j]]]) for i in range(7) for j in range(7)]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)


def sk_grid(x, implication, aggregation, defuzz):
    """The aggregate sampled on GRID points with skfuzzy primitives, then skfuzzy.defuzz."""
    uni = np.linspace(-1.0, 1.0, GRID)
    imp = {"Minimum": np.fmin, "Maximum": np.fmax, "BoundedDifference": lambda w, m: np.fmax(0.0, w + m - 1.0),
           "DrasticProduct": lambda w, m: np.where(w == 1.0, m, np.where(m == 1.0, w, 0.0))}[implication]
    agg = {"Maximum": np.fmax, "Minimum": np.fmin, "UnboundedSum": np.add, "BoundedSum": lambda a, b: np.fmin(1.0, a + b),
           "AlgebraicSum": lambda a, b: a + b - a * b}[aggregation]
    # Input memberships evaluated exactly at the crisp input (not interpolated on the grid).
    mu_s = [float(fuzz.trimf(np.array([x[0]]), list(tri(p)))[0]) for p in PEAKS]
    mu_ds = [float(fuzz.trimf(np.array([x[1]]), list(tri(p)))[0]) for p in PEAKS]
    out = np.ones_like(uni) if aggregation == "Minimum" else np.zeros_like(uni)
    table = rule_table()
    fired = False
    for i in range(7):
        for j in range(7):
            w = min(mu_s[i], mu_ds[j])
            if w > 0:
                fired = True
                out = agg(out, imp(w, fuzz.trimf(uni, list(tri(PEAKS[table[i][j]])))))
    if not fired or out.sum() == 0:
        return None
    return float(fuzz.defuzz(uni, out, defuzz))


def fsmc_fixture():
    pts = inputs(7)
    out = {"resolution": RESOLUTION, "grid": GRID, "peaks": PEAKS, "half_width": HALF, "rule_table": rule_table(),
           "inputs": [list(p) for p in pts], "fuzzylite": {}, "skfuzzy_grid": {}, "skfuzzy_ctrl": {}}
    for name, (imp, agg) in OPERATOR_SETS.items():
        for d in DEFUZZ:
            e = fl_fsmc(imp, agg, d)
            out["fuzzylite"][f"{name}/{d}"] = [fl_eval(e, p)[0] for p in pts]
            if imp != "DrasticProduct":
                out["skfuzzy_grid"][f"{name}/{d}"] = [sk_grid(p, imp, agg, d) for p in pts]
    # Min-Max: pyfuzzylite cannot aggregate with a t-norm, so scikit-fuzzy primitives only.
    for d in DEFUZZ:
        out["skfuzzy_grid"][f"MinMax/{d}"] = [sk_grid(p, "Maximum", "Minimum", d) for p in pts]
    for d in DEFUZZ:
        sim = sk_ctrl_system(d)
        vals = []
        for p in pts:
            sim.input["s"] = min(max(p[0], -1.0), 1.0)
            sim.input["ds"] = min(max(p[1], -1.0), 1.0)
            sim.compute()
            vals.append(float(sim.output["u"]))
        out["skfuzzy_ctrl"][f"MaxMin/{d}"] = vals
    out["skfuzzy_ctrl_inputs_clipped"] = True
    return out


GAUSS = [(-1.0, 0.4), (0.0, 0.4), (1.0, 0.4)]
CONSTS = [[-1.0, -0.6, -0.2], [-0.4, 0.0, 0.4], [0.2, 0.6, 1.0]]


def linear_coeffs(i, j):
    return [0.5 * (i - 1), -0.3 * (j - 1) + 0.1, 0.25 * (i + j) - 0.5]


def sugeno_engine(order, defuzz, conj="Minimum"):
    e = fl.Engine(name="sugeno")
    for name in ("x", "y"):
        v = fl.InputVariable(name=name, minimum=-2.0, maximum=2.0)
        v.terms = [fl.Gaussian(f"T{k}", m, s) for k, (m, s) in enumerate(GAUSS)]
        e.input_variables.append(v)
    z = fl.OutputVariable(name="z", minimum=-5.0, maximum=5.0, default_value=float("nan"))
    for i in range(3):
        for j in range(3):
            if order == 0:
                z.terms.append(fl.Constant(f"C{i}{j}", CONSTS[i][j]))
            else:
                z.terms.append(fl.Linear(f"C{i}{j}", linear_coeffs(i, j), e))
    z.defuzzifier = getattr(fl, defuzz)()
    e.output_variables.append(z)
    rb = fl.RuleBlock(conjunction=getattr(fl, conj)(), disjunction=fl.Maximum(), implication=None, activation=fl.General())
    for i in range(3):
        for j in range(3):
            rb.rules.append(fl.Rule.create(f"if x is T{i} and y is T{j} then z is C{i}{j}", e))
    e.rule_blocks.append(rb)
    return e


def sugeno_fixture():
    rng = np.random.default_rng(11)
    pts = [[float(a), float(b)] for a, b in rng.uniform(-2, 2, (60, 2))]
    out = {"gauss": GAUSS, "constants": CONSTS, "linear": [[linear_coeffs(i, j) for j in range(3)] for i in range(3)], "inputs": pts, "fuzzylite": {}}
    for order in (0, 1):
        for d in ("WeightedAverage", "WeightedSum"):
            e = sugeno_engine(order, d)
            out["fuzzylite"][f"order{order}/{d}"] = [fl_eval(e, p)[0] for p in pts]
    return out


def fbf_fixture():
    rng = np.random.default_rng(13)
    pts = [[float(a), float(b)] for a, b in rng.uniform(-2, 2, (60, 2))]
    theta = [CONSTS[i][j] for i in range(3) for j in range(3)]
    e = sugeno_engine(0, "WeightedAverage", conj="AlgebraicProduct")
    fl_vals = [fl_eval(e, p)[0] for p in pts]
    sk_vals, eps = [], []
    for p in pts:
        prod = np.array([fuzz.gaussmf(np.array([p[0]]), GAUSS[i][0], GAUSS[i][1])[0] * fuzz.gaussmf(np.array([p[1]]), GAUSS[j][0], GAUSS[j][1])[0]
                         for i in range(3) for j in range(3)])
        e_ = prod / prod.sum()
        eps.append([float(v) for v in e_])
        sk_vals.append(float(np.dot(theta, e_)))
    return {"gauss": GAUSS, "theta": theta, "inputs": pts, "fuzzylite": fl_vals, "skfuzzy": sk_vals, "basis": eps}


def main():
    check = "--check" in sys.argv[1:]
    out = ROOT / "tests/fixtures/fuzzy"
    for name, make in (("fsmc49", fsmc_fixture), ("sugeno", sugeno_fixture), ("fbf", fbf_fixture)):
        fx = make()
        fx["generator"] = "scripts/gen_fuzzy_fixtures.py"
        fx["peers"] = f"pyfuzzylite {fl.__version__}, scikit-fuzzy {fuzz.__version__}"
        emit(ROOT, out / f"{name}.json", json.dumps(fx), check)


if __name__ == "__main__":
    main()
