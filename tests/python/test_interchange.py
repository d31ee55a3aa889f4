"""Fuzzy interchange against the real peers: every tests/fixtures/fis system and the 49-rule
table under the paper's seven operator sets go fvsc -> .fis / FCL -> fvsc (identical numbers)
and fvsc -> .fis / FCL -> the fuzzylite 6 command-line tool (Debian's `fuzzylite`) -> FLL ->
pyfuzzylite, which must evaluate equal to fvsc at the same resolution to 1e-9."""
from __future__ import annotations

import math
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import fvsc
from fvsc import fuzzy

fl = pytest.importorskip("fuzzylite")

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import gen_fuzzy_fixtures as gen  # noqa: E402

FIS = ROOT / "tests/fixtures/fis"
FIXTURES = ["tipper.fis", "mamdani_methods.fis", "sugeno0.fis", "sugeno1.fis", "fsmc49.fis"]
SETS = {  # the paper's seven (implication, aggregation) pairs, fvsc_core::fuzzy::OperatorSet
    "MaxMin": ("minimum", "maximum"),
    "SumMin": ("minimum", "unbounded_sum"),
    "MaxBoundedProduct": ("bounded_difference", "maximum"),
    "MaxDrasticProduct": ("drastic_product", "maximum"),
    "MaxBoundedSum": ("minimum", "bounded_sum"),
    "MaxAlgebraicSum": ("minimum", "algebraic_sum"),
    "MinMax": ("maximum", "minimum"),
}
# fuzzylite aggregates with s-norms and implies with t-norms only: Min-max (max implication,
# min aggregation) has no fuzzylite form, so its tool run must fail, saying so.
NOT_IN_FUZZYLITE = {"MinMax"}
RESOLUTION = 100  # what fuzzylite's .fis and FCL importers give every integral defuzzifier


def fuzzylite_cli() -> str:
    path = shutil.which("fuzzylite")
    assert path, "the fuzzylite 6 command-line tool is missing: apt-get install fuzzylite (the test command does)"
    return path


def table(implication: str, aggregation: str, defuzzifier: str = "centroid") -> fuzzy.Engine:
    e = fuzzy.Engine("mamdani", implication=implication, integration="exact")
    e.name = "fsmc49"
    for name in ("s", "ds"):
        e.add_input(name, -1, 1, [(n, fuzzy.Triangle(*gen.tri(p))) for n, p in zip(gen.NAMES, gen.PEAKS)])
    e.add_output("u", -1, 1, [(n, fuzzy.Triangle(*gen.tri(p))) for n, p in zip(gen.NAMES, gen.PEAKS)],
                 aggregation=aggregation, defuzzifier=defuzzifier, no_fire="report")
    t = gen.rule_table()
    for i in range(7):
        for j in range(7):
            e.add_rule(f"if s is {gen.NAMES[i]} and ds is {gen.NAMES[j]} then u is {gen.NAMES[t[i][j]]}")
    return e


def points(e: fuzzy.Engine, n: int = 12) -> np.ndarray:
    axes = [np.linspace(v.minimum, v.maximum, n) + 0.013 * (v.maximum - v.minimum) * (np.arange(n) % 2)
            for v in e.inputs]
    axes = [np.clip(a, v.minimum, v.maximum) for a, v in zip(axes, e.inputs)]
    return np.stack([g.reshape(-1) for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def rows(e: fuzzy.Engine, x: np.ndarray) -> np.ndarray:
    """fvsc, row by row; NaN where no rule fires (the engine reports it)."""
    out = np.full((len(x), e.n_outputs), np.nan)
    for k, p in enumerate(x):
        try:
            out[k] = e.evaluate(p)
        except fvsc.FuzzyError as err:
            assert "no rule fired" in str(err), err
    return out


def pyfuzzylite(fll: str, x: np.ndarray) -> np.ndarray:
    engine = fl.FllImporter().from_string(fll)
    out = np.full((len(x), len(engine.output_variables)), np.nan)
    for k, p in enumerate(x):
        for v, xi in zip(engine.input_variables, p):
            v.value = float(xi)
        try:
            engine.process()
        except ZeroDivisionError:
            continue
        out[k] = [float(o.value) for o in engine.output_variables]
    return out


def through_fuzzylite(text: str, fmt: str, tmp: pathlib.Path) -> subprocess.CompletedProcess:
    src, dst = tmp / f"system.{fmt}", tmp / f"system_{fmt}.fll"
    src.write_text(text)
    return subprocess.run([fuzzylite_cli(), "-i", str(src), "-if", fmt, "-o", str(dst), "-of", "fll",
                           "-decimals", "17"], capture_output=True, text=True, timeout=60)


def check(e: fuzzy.Engine, tmp: pathlib.Path, name: str, worst: dict) -> None:
    x = points(e)
    want = rows(e, x)
    texts = {"fis": e.to_fis(), "fcl": e.to_fcl()}
    loaders = {"fis": fuzzy.Engine.from_fis, "fcl": fuzzy.Engine.from_fcl}
    for fmt, text in texts.items():
        back = loaders[fmt](text, integration=e.integration, resolution=e.resolution)
        assert [v.name for v in back.inputs + back.outputs] == [v.name for v in e.inputs + e.outputs]
        assert back.rules == e.rules, f"{name} via {fmt}"
        got = rows(back, x)
        assert np.array_equal(got, want, equal_nan=True), f"{name}: fvsc -> {fmt} -> fvsc differs"
        # fuzzylite 6 reads the text; pyfuzzylite evaluates what it writes as FLL.
        run = through_fuzzylite(text, fmt, tmp)
        if name.split("/")[0] in NOT_IN_FUZZYLITE:
            assert run.returncode != 0 or "error" in (run.stdout + run.stderr).lower(), \
                f"{name}: fuzzylite was expected to refuse max implication / min aggregation"
            continue
        assert run.returncode == 0, f"{name} via {fmt}: fuzzylite failed: {run.stdout}{run.stderr}"
        fll = (tmp / f"system_{fmt}.fll").read_text()
        peer = pyfuzzylite(fll, x)
        same_res = loaders[fmt](text, integration="midpoint", resolution=RESOLUTION)
        ours = rows(same_res, x)
        fired = ~np.isnan(peer)
        assert np.array_equal(fired, ~np.isnan(ours)), f"{name} via {fmt}: different no-fire points"
        err = float(np.max(np.abs(ours[fired] - peer[fired]))) if fired.any() else 0.0
        worst[f"{name} via {fmt}"] = err
        assert err <= 1e-9, f"{name} via {fmt}: |fvsc - pyfuzzylite| = {err:e}"


def test_fixtures_round_trip_and_equal_pyfuzzylite_through_the_fuzzylite_tool(tmp_path):
    fl.lib.abs_tolerance = 0.0
    worst: dict = {}
    for f in FIXTURES:
        e = fuzzy.Engine.from_fis(FIS / f, integration="midpoint", resolution=RESOLUTION)
        check(e, tmp_path, f, worst)
    assert len(worst) == 2 * len(FIXTURES)
    print(worst)


def test_the_49_rule_table_under_seven_operator_sets(tmp_path):
    fl.lib.abs_tolerance = 0.0
    worst: dict = {}
    for set_name, (imp, agg) in SETS.items():
        check(table(imp, agg), tmp_path, f"{set_name}/centroid", worst)
    for d in ("bisector", "mean_of_maximum", "smallest_of_maximum", "largest_of_maximum"):
        check(table("minimum", "maximum", d), tmp_path, f"MaxMin/{d}", worst)
    assert len(worst) == 2 * (len(SETS) - len(NOT_IN_FUZZYLITE) + 4)
    print(worst)


def test_loaded_engines_keep_names_and_stay_editable():
    tip = fuzzy.Engine.from_fis(FIS / "tipper.fis")
    assert [v.name for v in tip.inputs] == ["service", "food"] and tip.name == "tipper"
    assert [n for n, _ in tip.outputs[0].terms] == ["cheap", "average", "generous"]
    assert tip.rules[0] == "if service is poor or food is rancid then tip is cheap"
    tip.add_rule("if food is delicious then tip is average")
    assert "food is delicious then tip is average" in tip.to_fcl()
    fcl = fuzzy.Engine.from_fcl(tip.to_fcl())
    assert fcl.rules == tip.rules and math.isclose(fcl.evaluate([5.0, 5.0])[0], tip.evaluate([5.0, 5.0])[0], rel_tol=0.1)


def test_malformed_fcl_names_the_line():
    text = table("minimum", "maximum").to_fcl()
    lines = text.splitlines()
    k = next(i for i, l in enumerate(lines) if "TERM NM" in l)
    lines[k] = lines[k].replace("Triangle", "Triangel")
    with pytest.raises(fvsc.FisError, match=f"FCL line {k + 1}: unknown term class"):
        fuzzy.Engine.from_fcl("\n".join(lines))
    e = fuzzy.Engine("mamdani")
    e.add_input("x", 0, 1, [("N-B", fuzzy.Triangle(0, 0, 1))])
    e.add_output("y", 0, 1, [("P", fuzzy.Triangle(0, 1, 1))])
    e.add_rule("if x is N-B then y is P")
    assert e.evaluate([0.5]).shape == (1,)  # fvsc takes the name; the formats cannot carry it
    for export in (e.to_fis, e.to_fcl):
        with pytest.raises(fvsc.FuzzyError, match="term name is not an identifier"):
            export()
