"""Fuzzy inference in fuzzylite's vocabulary: terms, input and output variables, rules, an
engine with its t-norm (conjunction), s-norm (disjunction), implication, activation,
aggregation and defuzzifier; computed by fvsc-core in Rust.

Build an engine term by term and rule by rule::

    from fvsc import fuzzy
    e = fuzzy.Engine("mamdani")
    e.add_input("error", -1, 1).term("N", fuzzy.Triangle(-1, -1, 0)).term("P", fuzzy.Triangle(0, 1, 1))
    e.add_output("u", -1, 1).term("N", fuzzy.Triangle(-1, -1, 0)).term("P", fuzzy.Triangle(0, 1, 1))
    e.add_rule("if error is N then u is P").add_rule("if error is P then u is N")
    e.evaluate([0.3])

or load a MATLAB ``.fis`` file with ``Engine.from_fis`` or an FCL (IEC 61131-7) function block
with ``Engine.from_fcl``; ``to_fis()`` and ``to_fcl()`` write them, names kept.
"""
from __future__ import annotations

import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fvsc
from ._fvsc import FuzzyError, ShapeError
from ._explain import Explanation, OutputExplanation
from ._util import as_float, finite_scalar

__all__ = [
    "Explanation", "OutputExplanation", "Term", "Triangle", "Trapezoid", "Gaussian", "GaussianProduct", "Bell", "Sigmoid",
    "SigmoidDifference", "Constant", "Linear", "InputVariable", "OutputVariable", "Engine",
    "LIMITS", "FuzzyError",
]

LIMITS = dict(zip(("inputs", "outputs", "terms", "rules"), _fvsc._fuzzy_limits()))
#: How integral defuzzifiers integrate.
INTEGRATIONS = ("exact", "midpoint", "grid")
#: What an output reports when no rule fires.
NO_FIRE = ("default", "hold", "report")
#: What ``Engine.evaluate`` does with an input outside its universe (``Engine``'s docs).
OUT_OF_RANGE = ("clip", "warn", "error", "ignore")
"""Engine capacities: inputs, outputs, terms per variable, rules."""


class Term:
    """A membership function (or a Sugeno consequent), checked on construction."""

    kind = ""

    def __init__(self, *parameters: float) -> None:
        self.parameters: Tuple[float, ...] = tuple(finite_or_inf(p, self.kind) for p in parameters)
        _fvsc._term_membership(self.kind, list(self.parameters), np.zeros(0))

    def membership(self, x: Any) -> np.ndarray:
        """Membership degree at each ``x`` (same shape as ``x``)."""
        a = as_float(x, "x")
        out = _fvsc._term_membership(self.kind, list(self.parameters), a.reshape(-1))
        return out.reshape(a.shape)

    def _spec(self) -> Dict[str, Any]:
        return {"kind": self.kind, "parameters": list(self.parameters)}

    def __repr__(self) -> str:
        return f"{type(self).__name__}{self.parameters}"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.parameters == self.parameters  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((self.kind, self.parameters))


def finite_or_inf(p: Any, kind: str) -> float:
    """A real parameter (infinite shoulders allowed, NaN checked by the Rust constructor)."""
    a = as_float(p, f"{kind} parameter")
    if a.ndim != 0:
        raise ShapeError(f"{kind} parameter has shape {a.shape}, expected a scalar")
    return float(a)


class Triangle(Term):
    """Triangle with vertices ``a ≤ b ≤ c`` (skfuzzy ``trimf``)."""

    kind = "triangle"

    def __init__(self, a: float, b: float, c: float) -> None:
        super().__init__(a, b, c)


class Trapezoid(Term):
    """Trapezoid ``a ≤ b ≤ c ≤ d`` (skfuzzy ``trapmf``); infinite ends make shoulders."""

    kind = "trapezoid"

    def __init__(self, a: float, b: float, c: float, d: float) -> None:
        super().__init__(a, b, c, d)


class Gaussian(Term):
    """``exp(-(x - mean)² / (2 sigma²))`` (skfuzzy ``gaussmf``)."""

    kind = "gaussian"

    def __init__(self, mean: float, sigma: float) -> None:
        super().__init__(mean, sigma)


class GaussianProduct(Term):
    """Left half of one Gaussian, right half of another, 1 between (skfuzzy ``gauss2mf``)."""

    kind = "gaussian_product"

    def __init__(self, mean1: float, sigma1: float, mean2: float, sigma2: float) -> None:
        super().__init__(mean1, sigma1, mean2, sigma2)


class Bell(Term):
    """Generalised bell ``1 / (1 + |(x - center)/width|^(2 slope))`` (skfuzzy ``gbellmf``)."""

    kind = "bell"

    def __init__(self, center: float, width: float, slope: float) -> None:
        super().__init__(center, width, slope)


class Sigmoid(Term):
    """``1 / (1 + exp(-slope (x - inflection)))`` (skfuzzy ``sigmf``)."""

    kind = "sigmoid"

    def __init__(self, inflection: float, slope: float) -> None:
        super().__init__(inflection, slope)


class SigmoidDifference(Term):
    """Difference of two sigmoids (MATLAB ``dsigmf``)."""

    kind = "sigmoid_difference"

    def __init__(self, left: float, rising: float, right: float, falling: float) -> None:
        super().__init__(left, rising, right, falling)


class Constant(Term):
    """A constant: a zero-order Sugeno consequent."""

    kind = "constant"

    def __init__(self, value: float) -> None:
        super().__init__(value)


class Linear(Term):
    """First-order Sugeno consequent ``c0 x0 + ... + c_{n-1} x_{n-1} + c_n``."""

    kind = "linear"

    def __init__(self, *coefficients: float) -> None:
        super().__init__(*coefficients)


TermsArg = Union[None, Sequence[Tuple[str, Term]], "dict[str, Term]"]

_TERMS: Dict[str, type] = {c.kind: c for c in (Triangle, Trapezoid, Gaussian, GaussianProduct, Bell, Sigmoid,
                                                SigmoidDifference, Constant, Linear)}


def _read_text(path_or_text: Union[str, "os.PathLike[str]"], marker: str, what: str) -> str:
    """The text itself, or the file's text when given a path."""
    text = os.fspath(path_or_text) if isinstance(path_or_text, os.PathLike) else path_or_text
    if not isinstance(text, str):
        raise FuzzyError(f"expected a path or {what} text, got {type(path_or_text).__name__}")
    if "\n" not in text and marker not in text:
        from ._util import read_text

        return read_text(text, f"{what} file", _fvsc.FisError)
    return text


class _Variable:
    def __init__(self, name: str, minimum: float, maximum: float, terms: TermsArg, owner: Optional["Engine"]) -> None:
        if not isinstance(name, str) or not name or any(c.isspace() for c in name):
            raise FuzzyError(f"variable name must be a non-empty word, got {name!r}")
        self.name = name
        self.minimum = finite_scalar(minimum, f"{name} minimum")
        self.maximum = finite_scalar(maximum, f"{name} maximum")
        if not self.minimum < self.maximum:
            raise FuzzyError(f"variable {name!r} needs minimum < maximum, got [{self.minimum}, {self.maximum}]")
        self.terms: List[Tuple[str, Term]] = []
        self._owner = owner
        items = terms.items() if isinstance(terms, dict) else (terms or [])
        for n, t in items:
            self.term(n, t)

    def term(self, name: str, term: Term) -> "_Variable":
        """Adds a term (builder style: returns the variable)."""
        if not isinstance(name, str) or not name or any(c.isspace() for c in name):
            raise FuzzyError(f"term name must be a non-empty word, got {name!r}")
        if not isinstance(term, Term):
            raise FuzzyError(f"term {name!r} must be an fvsc.fuzzy.Term, got {type(term).__name__}")
        if any(n == name for n, _ in self.terms):
            raise FuzzyError(f"variable {self.name!r} already has a term {name!r}")
        if len(self.terms) >= LIMITS["terms"]:
            raise FuzzyError(f"variable {self.name!r}: at most {LIMITS['terms']} terms are supported")
        self.terms.append((name, term))
        if self._owner is not None:
            self._owner._changed()
        return self

    def _spec(self) -> Dict[str, Any]:
        return {"name": self.name, "minimum": self.minimum, "maximum": self.maximum,
                "terms": [{"name": n, **t._spec()} for n, t in self.terms]}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.minimum}, {self.maximum}, terms={[n for n, _ in self.terms]})"


class InputVariable(_Variable):
    """An input: name, universe ``[minimum, maximum]`` and named terms."""

    def __init__(self, name: str, minimum: float, maximum: float, terms: TermsArg = None) -> None:
        super().__init__(name, minimum, maximum, terms, None)


class OutputVariable(_Variable):
    """An output: universe, named terms, aggregation (an s-norm or ``"minimum"``), defuzzifier
    and what to report when no rule fires (``no_fire``: ``"default"`` → ``default_value``,
    ``"hold"`` → the previous value, ``"report"`` → ``FuzzyError``)."""

    def __init__(
        self,
        name: str,
        minimum: float,
        maximum: float,
        terms: TermsArg = None,
        *,
        aggregation: str = "maximum",
        defuzzifier: str = "centroid",
        no_fire: str = "default",
        default_value: float = 0.0,
    ) -> None:
        super().__init__(name, minimum, maximum, terms, None)
        # Any vocabulary's name (fvsc's, MATLAB's, FCL's), stored as fvsc's; checked here.
        self.aggregation = _fvsc._operator_name("aggregation", aggregation)
        self.defuzzifier = _fvsc._operator_name("defuzzifier", defuzzifier)
        if no_fire not in NO_FIRE:
            raise FuzzyError(f"unknown no-fire policy {no_fire!r} (one of {', '.join(NO_FIRE)})")
        self.no_fire = no_fire
        self.default_value = finite_scalar(default_value, "default_value")

    def _out_spec(self) -> Dict[str, Any]:
        return {**self._spec(), "aggregation": self.aggregation, "defuzzifier": self.defuzzifier,
                "no_fire": self.no_fire, "default_value": self.default_value}


class Engine:
    """A Mamdani or Takagi-Sugeno engine. Operators by fuzzylite name: t-norms ``minimum``,
    ``algebraic_product``, ``bounded_difference``, ``drastic_product``, ``einstein_product``,
    ``hamacher_product``; s-norms ``maximum``, ``algebraic_sum``, ``bounded_sum``,
    ``drastic_sum``, ``einstein_sum``, ``unbounded_sum``; implication a t-norm or ``maximum``;
    activation ``"general"`` or a threshold in [0, 1]. Integral defuzzifiers (``centroid``,
    ``bisector``, ``mean_of_maximum``, ``smallest_of_maximum``, ``largest_of_maximum``)
    integrate ``exact``\\ ly (triangles and trapezoids), by ``midpoint`` samples (fuzzylite) or
    on a ``grid`` of ``resolution`` points (scikit-fuzzy, MATLAB); Sugeno outputs use
    ``weighted_average`` or ``weighted_sum``.

    Every operator may also be given by its MATLAB ``.fis`` name (``min``, ``prod``, ``max``,
    ``probor``, ``mom``, ``som``, ``lom``, ``wtaver``, ...) or its FCL name (``MIN``, ``PROD``,
    ``ASUM``, ``COG``, ``MM``, ...), the names the importers read; it is stored by its fvsc name.
    Every option is checked here, an unknown name's ``FuzzyError`` listing the valid ones.

    ``out_of_range`` is what :meth:`evaluate` does with an input outside its variable's universe
    ``[minimum, maximum]``: ``"clip"`` (the default; as scikit-fuzzy) evaluates at the nearest
    end, ``"warn"`` does the same with a ``RuntimeWarning`` (MATLAB warns), ``"error"`` raises
    ``FuzzyError`` naming the input and the value, ``"ignore"`` evaluates the terms where they
    are (fuzzylite: outside every term, no rule fires and the output is its no-fire value). A
    non-finite input (±inf, NaN) is not out of range but an error under every policy
    (``NonFiniteError`` naming it)."""

    def __init__(
        self,
        kind: str = "mamdani",
        *,
        inputs: Iterable[InputVariable] = (),
        outputs: Iterable[OutputVariable] = (),
        rules: Iterable[str] = (),
        conjunction: str = "minimum",
        disjunction: str = "maximum",
        implication: str = "minimum",
        activation: Union[str, float] = "general",
        integration: str = "exact",
        resolution: int = 101,
        out_of_range: str = "clip",
    ) -> None:
        if kind not in ("mamdani", "sugeno"):
            raise FuzzyError(f"kind must be 'mamdani' or 'sugeno', got {kind!r}")
        if integration not in INTEGRATIONS:
            raise FuzzyError(f"unknown integration {integration!r} (one of {', '.join(INTEGRATIONS)})")
        if out_of_range not in OUT_OF_RANGE:
            raise FuzzyError(f"unknown out_of_range policy {out_of_range!r} (one of {', '.join(OUT_OF_RANGE)})")
        if activation != "general" and not isinstance(activation, (int, float)):
            raise FuzzyError(f"activation must be 'general' or a threshold, got {activation!r}")
        if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or not 2 <= resolution <= 1_000_000:
            raise FuzzyError(f"resolution must be an integer in [2, 1e6], got {resolution!r}")
        self.kind = kind
        self.conjunction = _fvsc._operator_name("t-norm", conjunction)
        self.disjunction = _fvsc._operator_name("s-norm", disjunction)
        self.implication = _fvsc._operator_name("implication", implication)
        self.activation = activation
        self.out_of_range = out_of_range
        self.integration = integration
        self.resolution = int(resolution)
        self.inputs: List[InputVariable] = []
        self.outputs: List[OutputVariable] = []
        self.rules: List[str] = []
        self._compiled: Optional[_fvsc._Engine] = None
        self._bounds: Optional[Tuple[np.ndarray, np.ndarray]] = None  # the compiled inputs' universes
        self.name = "fvsc"
        for v in inputs:
            self._adopt(v, self.inputs)
        for o in outputs:
            self._adopt(o, self.outputs)
        for r in rules:
            self.add_rule(r)

    @classmethod
    def from_fis(cls, path_or_text: Union[str, "os.PathLike[str]"], *, integration: str = "grid", resolution: int = 101) -> "Engine":
        """Loads a MATLAB ``.fis`` system from a path or its text (``FisError`` names the
        line), names included: an ordinary engine, editable and exportable. MATLAB integrates
        on 101 grid points, hence the defaults."""
        return cls._from_text(_read_text(path_or_text, "[System]", ".fis"), "fis", integration, resolution)

    @classmethod
    def from_fcl(cls, path_or_text: Union[str, "os.PathLike[str]"], *, integration: str = "midpoint", resolution: int = 100) -> "Engine":
        """Loads an FCL (IEC 61131-7) function block from a path or its text (fuzzylite's
        dialect and the standard's; ``FisError`` names the line), names included. fuzzylite
        integrates on 100 midpoints, hence the defaults."""
        return cls._from_text(_read_text(path_or_text, "FUNCTION_BLOCK", "FCL"), "fcl", integration, resolution)

    @classmethod
    def _from_text(cls, text: str, fmt: str, integration: str, resolution: int) -> "Engine":
        probe = cls(integration=integration, resolution=resolution)  # checks both first
        spec = _fvsc._Engine._recipe(text, fmt, integration, probe.resolution)

        def terms(v: Dict[str, Any]) -> List[Tuple[str, Term]]:
            return [(t["name"], _TERMS[t["kind"]](*t["parameters"])) for t in v["terms"]]

        act = spec["activation"]
        engine = cls(spec["kind"], conjunction=spec["conjunction"], disjunction=spec["disjunction"],
                     implication=spec["implication"], activation="general" if act is None else act,
                     integration=integration, resolution=probe.resolution,
                     inputs=[InputVariable(v["name"], v["minimum"], v["maximum"], terms(v)) for v in spec["inputs"]],
                     outputs=[OutputVariable(v["name"], v["minimum"], v["maximum"], terms(v),
                                             aggregation=v["aggregation"], defuzzifier=v["defuzzifier"],
                                             no_fire=v["no_fire"], default_value=v["default_value"])
                              for v in spec["outputs"]],
                     rules=spec["rules"])
        engine.name = spec["name"]
        return engine

    def _recipe(self) -> Dict[str, Any]:
        """The engine's description, the dict Rust builds it from (``EngineSpec``)."""
        act = None if self.activation == "general" else float(self.activation)
        return {"name": self.name, "kind": self.kind, "conjunction": self.conjunction,
                "disjunction": self.disjunction, "implication": self.implication, "activation": act,
                "integration": self.integration, "resolution": self.resolution,
                "inputs": [v._spec() for v in self.inputs], "outputs": [o._out_spec() for o in self.outputs],
                "rules": list(self.rules)}

    def to_fis(self) -> str:
        """The engine as MATLAB ``.fis`` text: names kept, numbers exact, so ``from_fis`` of it
        evaluates identically (with the same ``integration``, which ``.fis`` does not carry).
        Beyond MATLAB: fuzzylite's norm names, and ``% fvsc:`` comments for an activation
        threshold and the no-fire policies. Raises ``FuzzyError`` for what ``.fis`` cannot
        hold (outputs with different aggregations or defuzzifiers)."""
        return _fvsc._Engine._export("fis", self._recipe())

    def to_fcl(self) -> str:
        """The engine as an FCL function block in fuzzylite's dialect (names kept, numbers
        exact); ``from_fcl`` of it evaluates identically."""
        return _fvsc._Engine._export("fcl", self._recipe())

    def __getstate__(self) -> Dict[str, Any]:
        """Pickling: the recipe (variables, terms, rules, operators); the compiled engine is
        rebuilt on load (a ``hold`` output starts again from its default)."""
        state = dict(self.__dict__)
        state["_compiled"] = None
        state["_bounds"] = None
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        state.pop("_fis", None)
        state.pop("_fis_text", None)
        state.setdefault("name", "fvsc")
        state.setdefault("out_of_range", "clip")
        state.setdefault("_bounds", None)
        self.__dict__.update(state)

    def _adopt(self, v: Any, into: list) -> None:
        kind = InputVariable if into is self.inputs else OutputVariable
        if not isinstance(v, kind):
            raise FuzzyError(f"expected an {kind.__name__}, got {type(v).__name__}")
        if any(x.name == v.name for x in self.inputs + self.outputs):
            raise FuzzyError(f"a variable named {v.name!r} already exists")
        limit = LIMITS["inputs" if kind is InputVariable else "outputs"]
        if len(into) >= limit:
            raise FuzzyError(f"at most {limit} {'inputs' if kind is InputVariable else 'outputs'} are supported")
        v._owner = self
        into.append(v)
        self._changed()

    def _changed(self) -> None:
        self._compiled = None
        self._bounds = None

    def add_input(self, name: str, minimum: float, maximum: float, terms: TermsArg = None) -> InputVariable:
        """Adds and returns an input variable (add terms with ``.term(name, Term)``)."""
        v = InputVariable(name, minimum, maximum, terms)
        self._adopt(v, self.inputs)
        return v

    def add_output(self, name: str, minimum: float, maximum: float, terms: TermsArg = None, **options: Any) -> OutputVariable:
        """Adds and returns an output variable; ``options`` as for ``OutputVariable``."""
        v = OutputVariable(name, minimum, maximum, terms, **options)
        self._adopt(v, self.outputs)
        return v

    def add_rule(self, text: str) -> "Engine":
        """Adds a rule such as ``"if e is N and de is not P then u is Z with 0.5"``
        (checked when the engine is next used)."""
        if not isinstance(text, str):
            raise FuzzyError(f"a rule is text, got {type(text).__name__}")
        if len(self.rules) >= LIMITS["rules"]:
            raise FuzzyError(f"at most {LIMITS['rules']} rules are supported")
        self.rules.append(text)
        self._changed()
        return self

    def _engine(self) -> "_fvsc._Engine":
        if self._compiled is None:
            self._compiled = _fvsc._Engine.build(self._recipe())
            self._bounds = (np.array([v.minimum for v in self.inputs]), np.array([v.maximum for v in self.inputs]))
        return self._compiled

    def is_ready(self) -> bool:
        """Whether the engine can run (``evaluate`` raises the reason when it cannot)."""
        try:
            self._engine()
            return True
        except FuzzyError:
            return False

    @property
    def n_inputs(self) -> int:
        """Number of inputs."""
        return len(self.inputs)

    @property
    def n_outputs(self) -> int:
        """Number of outputs."""
        return len(self.outputs)

    def evaluate(self, x: Any) -> np.ndarray:
        """Crisp outputs for one input vector ``(n_inputs,)`` → ``(n_outputs,)``, or for the
        rows of an ``(m, n_inputs)`` array → ``(m, n_outputs)`` (in order: ``hold`` outputs
        carry state from row to row). Computed in Rust without the GIL. An input outside its
        universe is handled by the engine's ``out_of_range`` policy (class docs)."""
        e = self._engine()
        a = self._in_range(as_float(x, "x"))
        if a.ndim == 1:
            if a.shape[0] != e.n_inputs:
                raise ShapeError(f"x has shape {a.shape}, expected ({e.n_inputs},) or (m, {e.n_inputs})")
            return e._evaluate1(a)
        if a.ndim == 2 and a.shape[1] == e.n_inputs:
            return e._evaluate(a).reshape(a.shape[0], e.n_outputs)
        raise ShapeError(f"x has shape {a.shape}, expected ({e.n_inputs},) or (m, {e.n_inputs})")

    def _in_range(self, a: np.ndarray) -> np.ndarray:
        """``a`` (inputs in the last axis) after the ``out_of_range`` policy."""
        if self.out_of_range == "ignore" or a.ndim not in (1, 2) or a.shape[-1] != len(self.inputs):
            return a  # shapes are evaluate's to refuse
        self._engine()
        assert self._bounds is not None
        lo, hi = self._bounds
        # Only finite values are in or out of range: ±inf and NaN go on to the engine, whose
        # NonFiniteError names them (clipping ±inf would evaluate them silently at an end).
        outside = ((a < lo) | (a > hi)) & np.isfinite(a)
        if not outside.any():
            return a
        at = np.argwhere(outside)[0]
        j = int(at[-1])
        v = self.inputs[j]
        what = (f"input {v.name!r} = {float(a[tuple(at)])!r} is outside its universe [{v.minimum}, {v.maximum}]"
                + (f" (row {int(at[0])})" if a.ndim == 2 else ""))
        if self.out_of_range == "error":
            raise FuzzyError(what)
        if self.out_of_range == "warn":
            import warnings

            warnings.warn(f"{what}: evaluated at the nearest end", RuntimeWarning, stacklevel=3)
        return np.where(np.isfinite(a), np.clip(a, lo, hi), a)

    def explain(self, x: Any, *, samples: int = 201) -> "Explanation":
        """What the engine computes at one input vector ``x`` ``(n_inputs,)``: every rule's
        activation degree and whether it fires, each output's aggregated fuzzy set (sampled at
        ``samples`` points over its universe, and its exact pieces / polygon vertices for
        triangle and trapezoid terms) or, for Sugeno, each rule's consequent value, and the
        crisp outputs. Runs on a copy: a ``hold`` output's state is left as it was."""
        from ._explain import explain

        return explain(self, x, samples)

    def plot(self, variable: str, *, ax: Any = None, samples: int = 401) -> Any:
        """A matplotlib figure of one variable's terms (by name; ``fvsc[plot]``)."""
        from ._explain import plot_terms

        return plot_terms(self, variable, ax, samples)

    def plot_surface(self, x_var: str, y_var: str, *, output: Optional[str] = None,
                     inputs: Optional[Dict[str, float]] = None, resolution: int = 41, ax: Any = None) -> Any:
        """The control surface of ``output`` (default: the first) over inputs ``x_var`` and
        ``y_var``, on a ``resolution`` × ``resolution`` grid, other inputs held at ``inputs``
        (default: mid-range); a matplotlib 3-D figure (``fvsc[plot]``)."""
        from ._explain import plot_surface

        return plot_surface(self, x_var, y_var, output, inputs, resolution, ax)

    def __repr__(self) -> str:
        return f"Engine({self.kind!r}, inputs={[v.name for v in self.inputs]}, outputs={[v.name for v in self.outputs]}, rules={len(self.rules)})"
