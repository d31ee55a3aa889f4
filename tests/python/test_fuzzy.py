"""fvsc.fuzzy against live scikit-fuzzy and pyfuzzylite on the fuzzy fixtures' systems (built
here with the builder API and loaded from .fis), batches against rows, and bad input of every
kind raising a ValueError subclass."""
import pathlib
import sys

import numpy as np
import pytest
import skfuzzy as fuzz
from hypothesis import given, settings, strategies as st

import fvsc
from fvsc import fuzzy
from strategies import junk

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import gen_fuzzy_fixtures as gen  # noqa: E402  (the fixture generator's peer-side systems)

FIS = ROOT / "tests/fixtures/fis"
OPS = {  # fixture name -> (implication, aggregation) in fvsc.fuzzy names
    "MaxMin": ("minimum", "maximum"),
    "SumMin": ("minimum", "unbounded_sum"),
    "MaxBoundedProduct": ("bounded_difference", "maximum"),
    "MaxBoundedSum": ("minimum", "bounded_sum"),
    "MaxAlgebraicSum": ("minimum", "algebraic_sum"),
}
DEFUZZ = {"centroid": "centroid", "bisector": "bisector", "mom": "mean_of_maximum"}


def fsmc49(implication="minimum", aggregation="maximum", defuzzifier="centroid", integration="exact", resolution=101):
    e = fuzzy.Engine("mamdani", implication=implication, integration=integration, resolution=resolution)
    for name in ("s", "ds"):
        v = e.add_input(name, -1, 1)
        for n, p in zip(gen.NAMES, gen.PEAKS):
            v.term(n, fuzzy.Triangle(*gen.tri(p)))
    e.add_output("u", -1, 1, [(n, fuzzy.Triangle(*gen.tri(p))) for n, p in zip(gen.NAMES, gen.PEAKS)],
                 aggregation=aggregation, defuzzifier=defuzzifier)
    table = gen.rule_table()
    for i in range(7):
        for j in range(7):
            e.add_rule(f"if s is {gen.NAMES[i]} and ds is {gen.NAMES[j]} then u is {gen.NAMES[table[i][j]]}")
    return e


def points(n=40, seed=3):
    return np.random.default_rng(seed).uniform(-1, 1, (n, 2))


@pytest.mark.parametrize("ops", sorted(OPS))
@pytest.mark.parametrize("d", sorted(DEFUZZ))
def test_grid_mode_equals_scikit_fuzzy_primitives(ops, d):
    imp, agg = OPS[ops]
    e = fsmc49(imp, agg, DEFUZZ[d], integration="grid", resolution=gen.GRID)
    names = {"minimum": "Minimum", "bounded_difference": "BoundedDifference", "maximum": "Maximum",
             "unbounded_sum": "UnboundedSum", "bounded_sum": "BoundedSum", "algebraic_sum": "AlgebraicSum"}
    for x in points():
        want = gen.sk_grid(x, names[imp], names[agg], d)
        got = e.evaluate(x)[0]
        assert want is not None and abs(got - want) <= 1e-9, (ops, d, x, got, want)


def test_exact_centroid_against_scikit_fuzzy_control_system():
    e = fsmc49(defuzzifier="centroid")
    sim = gen.sk_ctrl_system("centroid")
    dx = 2.0 / (gen.GRID - 1)
    for x in points(25, 5):
        sim.input["s"], sim.input["ds"] = x
        sim.compute()
        assert abs(e.evaluate(x)[0] - sim.output["u"]) <= 500 * dx * dx


def test_term_memberships_equal_scikit_fuzzy():
    x = np.linspace(-3, 3, 601)
    pairs = [
        (fuzzy.Triangle(-1, 0.2, 2), fuzz.trimf(x, [-1, 0.2, 2])),
        (fuzzy.Trapezoid(-2, -1, 0.5, 2), fuzz.trapmf(x, [-2, -1, 0.5, 2])),
        (fuzzy.Gaussian(0.3, 0.7), fuzz.gaussmf(x, 0.3, 0.7)),
        (fuzzy.GaussianProduct(-0.5, 0.4, 0.8, 0.6), fuzz.gauss2mf(x, -0.5, 0.4, 0.8, 0.6)),
        (fuzzy.Bell(0.1, 1.5, 2.0), fuzz.gbellmf(x, 1.5, 2.0, 0.1)),
        (fuzzy.Sigmoid(0.4, 3.0), fuzz.sigmf(x, 0.4, 3.0)),
    ]
    for term, want in pairs:
        np.testing.assert_allclose(term.membership(x), want, rtol=0, atol=1e-12, err_msg=repr(term))
    assert fuzzy.Triangle(0, 1, 2).membership(np.ones((2, 3))).shape == (2, 3)


def test_sugeno_equals_pyfuzzylite():
    pts = np.random.default_rng(2).uniform(-2, 2, (30, 2))
    for order in (0, 1):
        for d in ("WeightedAverage", "WeightedSum"):
            peer = gen.sugeno_engine(order, d)
            e = fuzzy.Engine("sugeno")
            for name in ("x", "y"):
                e.add_input(name, -2, 2, [(f"T{k}", fuzzy.Gaussian(m, s)) for k, (m, s) in enumerate(gen.GAUSS)])
            out = e.add_output("z", -5, 5, defuzzifier="weighted_average" if d == "WeightedAverage" else "weighted_sum")
            for i in range(3):
                for j in range(3):
                    out.term(f"C{i}{j}", fuzzy.Constant(gen.CONSTS[i][j]) if order == 0 else fuzzy.Linear(*gen.linear_coeffs(i, j)))
                    e.add_rule(f"if x is T{i} and y is T{j} then z is C{i}{j}")
            got = e.evaluate(pts)[:, 0]
            want = [gen.fl_eval(peer, p)[0] for p in pts]
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_fis_file_equals_the_builder():
    loaded = fuzzy.Engine.from_fis(FIS / "fsmc49.fis", integration="exact")
    built = fsmc49()
    x = points(50, 9)
    np.testing.assert_array_equal(loaded.evaluate(x), built.evaluate(x))
    assert (loaded.n_inputs, loaded.n_outputs) == (2, 1)
    text = (FIS / "tipper.fis").read_text()
    tip = fuzzy.Engine.from_fis(text)
    assert np.all(np.isfinite(tip.evaluate(np.array([[3.0, 8.0], [9.0, 2.0]]))))
    for f in sorted(FIS.glob("*.fis")):
        e = fuzzy.Engine.from_fis(str(f))
        assert e.evaluate(np.zeros((3, e.n_inputs)) + 0.5).shape == (3, e.n_outputs)


def test_batch_equals_rows():
    e = fsmc49(defuzzifier="bisector")
    x = points(60, 1)
    batch = e.evaluate(x)
    assert batch.shape == (60, 1)
    rows = np.array([e.evaluate(r) for r in x])
    np.testing.assert_array_equal(batch, rows)
    np.testing.assert_array_equal(e.evaluate(np.asfortranarray(x)), batch)
    np.testing.assert_array_equal(e.evaluate(x.astype(np.float32)), e.evaluate(x.astype(np.float32).astype(np.float64)))


def test_errors_name_what_is_wrong():
    with pytest.raises(fvsc.FisError, match="line"):
        fuzzy.Engine.from_fis((FIS / "fsmc49.fis").read_text().replace("'trimf'", "'blobmf'", 1))
    with pytest.raises(fvsc.FisError):
        fuzzy.Engine.from_fis("/nonexistent/file.fis")
    with pytest.raises(fvsc.FuzzyError, match="rule 0"):
        e = fsmc49()
        e.rules[0] = "if s is XX then u is Z"
        e._changed()
        e.evaluate([0, 0])
    with pytest.raises(fvsc.FuzzyError, match="triangle"):
        fuzzy.Triangle(1, 0, -1)
    with pytest.raises(fvsc.FuzzyError, match="already"):
        fuzzy.Engine().add_input("x", 0, 1).term("A", fuzzy.Triangle(0, 0, 1)).term("A", fuzzy.Triangle(0, 1, 1))
    with pytest.raises(fvsc.FuzzyError, match="no rules"):
        e = fuzzy.Engine()
        e.add_input("x", 0, 1, [("A", fuzzy.Triangle(0, 0, 1))])
        e.add_output("y", 0, 1, [("A", fuzzy.Triangle(0, 0, 1))])
        e.evaluate([0.5])
    e = fsmc49()
    with pytest.raises(fvsc.ShapeError):
        e.evaluate([0.1, 0.2, 0.3])
    with pytest.raises(fvsc.NonFiniteError, match="row 1"):
        e.evaluate([[0, 0], [np.nan, 0]])
    with pytest.raises(fvsc.FuzzyError, match="inputs"):
        big = fuzzy.Engine()
        for k in range(fuzzy.LIMITS["inputs"] + 1):
            big.add_input(f"x{k}", 0, 1)
    assert issubclass(fvsc.FisError, ValueError) and issubclass(fvsc.FuzzyError, ValueError)


def test_no_fire_policies():
    def one(**kw):
        e = fuzzy.Engine()
        e.add_input("x", 0, 1, [("A", fuzzy.Triangle(0, 0, 0.5))])
        e.add_output("y", 0, 1, [("B", fuzzy.Triangle(0, 0.5, 1))], **kw)
        return e.add_rule("if x is A then y is B")
    assert one(no_fire="default", default_value=-1.0).evaluate([0.9])[0] == -1.0
    h = one(no_fire="hold")
    first = h.evaluate([0.1])[0]
    assert h.evaluate([0.9])[0] == first
    with pytest.raises(fvsc.FuzzyError, match="no rule fired"):
        one(no_fire="report").evaluate([0.9])


ENGINE = fsmc49()
arrays = junk(2, [(2,), (5, 2), (0, 2)])


@pytest.mark.parametrize("policy", ["clip", "warn", "error", "ignore"])
@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
def test_non_finite_inputs_are_errors_under_every_out_of_range_policy(policy, bad):
    e = fsmc49()
    e.out_of_range = policy
    for x in ([bad, 0.0], [[0.1, 0.2], [0.0, bad]]):
        with pytest.raises(fvsc.NonFiniteError, match="not finite"):
            e.evaluate(np.array(x))


@settings(max_examples=300, deadline=None)
@given(x=arrays)
def test_fuzz_evaluate(x):
    try:
        y = ENGINE.evaluate(x)
    except ValueError:
        return
    a = np.asarray(x, dtype=np.float64)
    assert a.shape[-1] == 2 and np.all(np.isfinite(a)) and np.all(np.isfinite(y))


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from([fuzzy.Triangle, fuzzy.Trapezoid, fuzzy.Gaussian, fuzzy.GaussianProduct, fuzzy.Bell,
                             fuzzy.Sigmoid, fuzzy.SigmoidDifference, fuzzy.Constant, fuzzy.Linear]),
       params=st.lists(st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=2), max_size=5),
       x=arrays)
def test_fuzz_terms(kind, params, x):
    try:
        t = kind(*params)
    except (ValueError, TypeError):
        return  # a wrong parameter count is a TypeError of the Python signature
    try:
        m = t.membership(x)
    except ValueError:
        return
    assert m.shape == np.shape(x)


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200) | st.sampled_from([(FIS / "tipper.fis").read_text()[:k] for k in range(0, 1200, 37)]))
def test_fuzz_fis_text(text):
    try:
        fuzzy.Engine.from_fis(text + "\n")
    except ValueError:
        pass


FCL = fuzzy.Engine.from_fis(FIS / "tipper.fis").to_fcl()


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200) | st.sampled_from([FCL[:k] for k in range(0, len(FCL), 41)]))
def test_fuzz_fcl_text(text):
    try:
        e = fuzzy.Engine.from_fcl(text + "\n")
    except ValueError:
        return
    e.to_fcl()


@settings(max_examples=200, deadline=None)
@given(x=junk(2, [(2,)]), samples=st.integers(-3, 5000) | st.sampled_from([None, 2.5, "many"]))
def test_fuzz_explain(x, samples):
    try:
        ex = ENGINE.explain(x, samples=samples)
    except ValueError:
        return
    assert np.all(np.isfinite(ex.activation)) and ex.value is None or np.all(np.isfinite(ex.value))


def test_the_builder_reads_every_importer_s_names_and_checks_them_at_once():
    """MATLAB's and FCL's names, as the importers read them, stored as fvsc's; every option is
    checked when it is given, and an unknown name lists the valid ones."""
    e = fuzzy.Engine(conjunction="min", disjunction="probor", implication="prod")
    assert (e.conjunction, e.disjunction, e.implication) == ("minimum", "algebraic_sum", "algebraic_product")
    assert fuzzy.Engine(conjunction="PROD", implication="max").implication == "maximum"
    o = fuzzy.OutputVariable("u", -1, 1, aggregation="probor", defuzzifier="mom")
    assert (o.aggregation, o.defuzzifier) == ("algebraic_sum", "mean_of_maximum")
    assert fuzzy.OutputVariable("u", -1, 1, defuzzifier="COG", aggregation="MIN").aggregation == "minimum"
    with pytest.raises(fvsc.FuzzyError, match=r'unknown t-norm "mn" \(one of minimum \(min, MIN, Minimum\), '):
        fuzzy.Engine(conjunction="mn")
    with pytest.raises(fvsc.FuzzyError, match=r'unknown implication "sum"'):
        fuzzy.Engine(implication="sum")
    with pytest.raises(fvsc.FuzzyError, match=r'unknown defuzzifier "momo" \(one of centroid \(COG\), '):
        fuzzy.OutputVariable("u", -1, 1, defuzzifier="momo")
    with pytest.raises(fvsc.FuzzyError, match=r"unknown no-fire policy 'never' \(one of default, hold, report\)"):
        fuzzy.OutputVariable("u", -1, 1, no_fire="never")
    with pytest.raises(fvsc.FuzzyError, match=r"unknown integration 'simpson' \(one of exact, midpoint, grid\)"):
        fuzzy.Engine(integration="simpson")


def test_an_input_outside_its_universe_follows_the_stated_policy():
    import warnings

    e = fuzzy.Engine.from_fis(fvsc.data.path("fsmc49.fis"), integration="exact")
    assert e.out_of_range == "clip"
    edge = e.evaluate([1.0, -0.2])
    np.testing.assert_array_equal(e.evaluate([3.0, -0.2]), edge)               # clip: the nearest end
    np.testing.assert_array_equal(e.evaluate([[0.0, 0.0], [3.0, -0.2]])[1], edge)
    e.out_of_range = "warn"
    with pytest.warns(RuntimeWarning, match=r"input 's' = 3.0 is outside its universe \[-1.0, 1.0\]"):
        np.testing.assert_array_equal(e.evaluate([3.0, -0.2]), edge)
    e.out_of_range = "error"
    with pytest.raises(fvsc.FuzzyError, match=r"input 'ds' = -7.0 is outside its universe \[-1.0, 1.0\] \(row 1\)"):
        e.evaluate([[0.0, 0.0], [0.5, -7.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e.evaluate([0.5, 1.0])                                                  # the ends are inside
    assert e.explain([0.5, 1.0]).value is not None
    with pytest.raises(fvsc.FuzzyError, match="outside its universe"):
        e.explain([1.5, 0.0])
    with pytest.raises(fvsc.FuzzyError, match=r"unknown out_of_range policy 'wrap'"):
        fuzzy.Engine(out_of_range="wrap")
