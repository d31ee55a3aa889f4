"""Introspection: Engine.explain (per-rule activation, aggregated sets, exact pieces, crisp
value), Engine.plot / plot_surface, and the laws' fuzzy part (PDFuzzyVSC.explain)."""
from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest

import fvsc
from fvsc import control, fuzzy, reference

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIS = ROOT / "tests/fixtures/fis"


def fsmc(implication="minimum", aggregation="maximum", **kw) -> fuzzy.Engine:
    e = fuzzy.Engine.from_fis(FIS / "fsmc49.fis", integration="exact")
    e.implication = implication
    e.outputs[0].aggregation = aggregation
    for k, v in kw.items():
        setattr(e.outputs[0], k, v)
    e._changed()
    return e


def brute_membership(e: fuzzy.Engine, ex, u: np.ndarray) -> np.ndarray:
    """The aggregated set by its definition, from the terms and the rules' degrees."""
    out = e.outputs[0]
    terms = dict(out.terms)
    acc = np.zeros_like(u) if out.aggregation != "minimum" else np.ones_like(u)
    for rule, d, fired in zip(e.rules, ex.activation, ex.fired):
        if not fired:
            continue
        mu = terms[rule.split()[-1]].membership(u)
        imp = {"minimum": np.minimum(d, mu), "algebraic_product": d * mu}[e.implication]
        acc = {"maximum": np.maximum(acc, imp), "algebraic_sum": acc + imp - acc * imp}[out.aggregation]
    return acc


@pytest.mark.parametrize("imp,agg", [("minimum", "maximum"), ("algebraic_product", "algebraic_sum"),
                                     ("minimum", "algebraic_sum")])
def test_explain_gives_the_degrees_the_set_and_the_value(imp, agg):
    e = fsmc(imp, agg)
    x = np.array([0.23, -0.41])
    ex = e.explain(x, samples=301)
    assert ex.value is not None and ex.value[0] == e.evaluate(x)[0]
    assert len(ex.activation) == 49 and ex.rules == e.rules
    s, ds = e.inputs
    for k, rule in enumerate(e.rules):  # "if s is A and ds is B then u is C", min conjunction
        w = rule.split()
        want = min(dict(s.terms)[w[3]].membership(x[0]), dict(ds.terms)[w[7]].membership(x[1]))
        assert ex.activation[k] == pytest.approx(float(want), abs=1e-15)
    o = ex.outputs["u"]
    assert np.allclose(o.membership, brute_membership(e, ex, o.universe), atol=1e-12)
    # The exact pieces: polynomials in Bernstein form whose values match the set, and whose
    # centroid is the engine's exact answer.
    from math import comb
    area = moment = 0.0
    for x0, x1, c in o.pieces:
        n = len(c) - 1
        t = np.linspace(0, 1, 7)
        vals = sum(c[j] * comb(n, j) * t ** j * (1 - t) ** (n - j) for j in range(n + 1))
        assert np.allclose(vals, brute_membership(e, ex, x0 + (x1 - x0) * t), atol=1e-12)
        h = x1 - x0
        area += h * c.sum() / (n + 1)
        moment += x0 * h * c.sum() / (n + 1) + h * h * sum(cj * (j + 1) for j, cj in enumerate(c)) / ((n + 1) * (n + 2))
    assert moment / area == pytest.approx(ex.value[0], abs=1e-12)
    if agg == "maximum":
        v = o.vertices
        assert v is not None and v[0, 0] == -1.0 and v[-1, 0] == 1.0
    assert "value =" in str(ex)


def test_explain_sugeno_and_a_held_output_is_left_alone():
    e = fuzzy.Engine.from_fis(FIS / "sugeno0.fis", integration="exact")
    ex = e.explain([0.2, -0.3])
    z = ex.outputs[e.outputs[0].name].consequents
    w = ex.activation
    assert ex.value[0] == pytest.approx(float((w * z).sum() / w.sum()), rel=1e-13)
    h = fuzzy.Engine.from_fis(FIS / "tipper.fis", integration="exact")
    h.outputs[0].no_fire, h.outputs[0].default_value = "hold", 3.0
    h._changed()
    before = h.evaluate([5.0, 5.0])
    ex = h.explain([5.0, 5.0])
    assert ex.value is not None and np.array_equal(h.evaluate([5.0, 5.0]), before)
    with pytest.raises(fvsc.FuzzyError, match="shape"):
        h.explain([1.0])
    with pytest.raises(fvsc.NonFiniteError):
        h.explain([np.nan, 1.0])
    pickle.loads(pickle.dumps(ex))


def test_plots_draw_terms_and_surfaces(tmp_path):
    plt = pytest.importorskip("matplotlib.pyplot")
    e = fsmc()
    fig = e.plot("s")
    assert len(fig.axes[0].lines) == 7
    fig.savefig(tmp_path / "terms.png")
    fig = e.plot_surface("s", "ds", resolution=21)
    fig.savefig(tmp_path / "surface.png")
    assert (tmp_path / "surface.png").stat().st_size > 0
    plt.close("all")
    with pytest.raises(fvsc.FuzzyError, match="no variable named 'x'"):
        e.plot("x")
    with pytest.raises(fvsc.FuzzyError, match="two different inputs"):
        e.plot_surface("s", "s")


def test_a_laws_fuzzy_part():
    robot = fvsc.Robot.puma560().locked({3: 0.0, 4: 0.0, 5: 0.0})
    law = control.PDFuzzyVSC(kp=400.0, kv=40.0, lambda_=10.0, gamma=100.0)
    with pytest.raises(fvsc.ControlError, match="step it first"):
        law.explain()
    fvsc.simulate(robot, law, reference.Sine(0.2, 0.5), 0.3, 1e-3)
    part = law.explain()
    assert part["zeta"].shape == part["theta"].shape == (3, 7)
    assert np.allclose(part["zeta"].sum(axis=1), 1.0)
    assert np.allclose(part["estimate"], (part["zeta"] * part["theta"]).sum(axis=1))
    assert np.allclose(part["theta"], law.parameters)
    with pytest.raises(fvsc.ControlError, match="no adaptive fuzzy part"):
        pd = control.PD(kp=1.0, kv=1.0)
        pd.step(np.zeros(3), np.zeros(3), np.ones(3), np.zeros(3), np.zeros(3), 1e-3)
        pd.explain()
