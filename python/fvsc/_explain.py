"""What a fuzzy engine computes on the way to its outputs (``Engine.explain``), and its plots
(``Engine.plot``, ``Engine.plot_surface``; matplotlib, ``fvsc[plot]``)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._fvsc import FuzzyError


@dataclass
class OutputExplanation:
    """One output at one input. Mamdani: ``universe`` (samples over the output's range) and
    ``membership`` (the aggregated fuzzy set there); ``pieces``: the exact set as ``(x0, x1,
    coefficients)`` per piece (Bernstein coefficients on ``[x0, x1]``: two, its end values, for a
    linear piece; more under the algebraic sum), ``None`` when the terms are not triangles or
    trapezoids; ``vertices``: the exact polygon ``(k, 2)`` when every piece is linear.
    Sugeno: ``consequents``, each rule's ``z_i`` (0 for rules not naming this output)."""

    name: str
    universe: np.ndarray
    membership: np.ndarray
    pieces: Optional[List[Tuple[float, float, np.ndarray]]]
    consequents: np.ndarray
    value: Optional[float]

    @property
    def vertices(self) -> Optional[np.ndarray]:
        if self.pieces is None or any(len(c) != 2 for _, _, c in self.pieces):
            return None
        pts: List[Tuple[float, float]] = []
        for x0, x1, c in self.pieces:
            if not pts or pts[-1] != (x0, float(c[0])):
                pts.append((x0, float(c[0])))
            pts.append((x1, float(c[1])))
        return np.array(pts, dtype=float).reshape(-1, 2)


@dataclass
class Explanation:
    """``Engine.explain(x)``: ``rules`` (their text), ``activation`` (each rule's weight ×
    firing strength), ``fired`` (whether the activation lets it fire), ``outputs`` (by name)
    and ``value`` (the crisp outputs, as ``evaluate`` gives them; ``None`` when no rule fired
    and the output reports it)."""

    x: np.ndarray
    rules: List[str]
    activation: np.ndarray
    fired: np.ndarray
    outputs: Dict[str, OutputExplanation]
    value: Optional[np.ndarray]

    def __str__(self) -> str:
        lines = [f"x = {self.x.tolist()}"]
        for k in np.argsort(-self.activation, kind="stable"):
            if self.activation[k] > 0:
                mark = "" if self.fired[k] else " (below the activation threshold)"
                lines.append(f"  {self.activation[k]:.4f}  {self.rules[k]}{mark}")
        lines.append(f"value = {None if self.value is None else self.value.tolist()}")
        return "\n".join(lines)


def explain(engine: Any, x: Any, samples: int) -> Explanation:
    from ._util import as_float

    a = as_float(x, "x")
    if a.shape != (engine.n_inputs,):
        raise FuzzyError(f"x has shape {a.shape}, expected ({engine.n_inputs},)")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 2 <= samples <= 1_000_000:
        raise FuzzyError(f"samples must be an integer in [2, 1e6], got {samples!r}")
    a = engine._in_range(a)  # the engine's out_of_range policy, as evaluate applies it
    degrees, fired, outs, value = engine._engine()._explain(np.ascontiguousarray(a), int(samples))
    vals = None if value is None else np.array(value)
    outputs = {}
    for k, (o, (uni, mem, pieces, cons)) in enumerate(zip(engine.outputs, outs)):
        pcs = None if pieces is None else [(float(x0), float(x1), np.array(c)) for x0, x1, c in pieces]
        outputs[o.name] = OutputExplanation(o.name, np.array(uni), np.array(mem), pcs, np.array(cons),
                                            None if vals is None else float(vals[k]))
    return Explanation(a, list(engine.rules), np.array(degrees), np.array(fired, dtype=bool), outputs, vals)


def _variable(engine: Any, name: str) -> Any:
    for v in engine.inputs + engine.outputs:
        if v.name == name:
            return v
    raise FuzzyError(f"no variable named {name!r} (have {[v.name for v in engine.inputs + engine.outputs]})")


def plot_terms(engine: Any, variable: str, ax: Any, samples: int) -> Any:
    import matplotlib.pyplot as plt

    v = _variable(engine, variable)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 3))
    else:
        fig = ax.figure
    x = np.linspace(v.minimum, v.maximum, samples)
    for name, term in v.terms:
        if term.kind in ("constant", "linear"):
            continue  # Sugeno consequents are not membership functions
        ax.plot(x, term.membership(x), label=name)
    ax.set_xlim(v.minimum, v.maximum)
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlabel(v.name)
    ax.set_ylabel("membership")
    ax.legend(loc="upper right", fontsize="small", ncol=max(1, len(v.terms) // 4))
    return fig


def plot_surface(engine: Any, x_var: str, y_var: str, output: Optional[str], inputs: Optional[Dict[str, float]],
                 resolution: int, ax: Any) -> Any:
    import matplotlib.pyplot as plt

    names = [v.name for v in engine.inputs]
    for n in (x_var, y_var):
        if n not in names:
            raise FuzzyError(f"no input named {n!r} (inputs: {names})")
    if x_var == y_var:
        raise FuzzyError("x_var and y_var must be two different inputs")
    outs = [o.name for o in engine.outputs]
    out = outs[0] if output is None else output
    if out not in outs:
        raise FuzzyError(f"no output named {out!r} (outputs: {outs})")
    fixed = dict(inputs or {})
    for n, v in fixed.items():
        if n not in names or n in (x_var, y_var):
            raise FuzzyError(f"inputs fixes {n!r}, which is not another input of the engine")
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
            raise FuzzyError(f"inputs[{n!r}] must be a finite number, got {v!r}")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or not 2 <= resolution <= 1000:
        raise FuzzyError(f"resolution must be an integer in [2, 1000], got {resolution!r}")
    vx, vy = _variable(engine, x_var), _variable(engine, y_var)
    gx, gy = np.meshgrid(np.linspace(vx.minimum, vx.maximum, resolution),
                         np.linspace(vy.minimum, vy.maximum, resolution))
    pts = np.empty((gx.size, len(names)))
    for k, v in enumerate(engine.inputs):
        pts[:, k] = gx.ravel() if v.name == x_var else gy.ravel() if v.name == y_var else \
            float(fixed.get(v.name, 0.5 * (v.minimum + v.maximum)))
    z = engine.evaluate(pts)[:, outs.index(out)].reshape(gx.shape)
    if ax is None:
        fig = plt.figure(figsize=(6, 4.5))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    ax.plot_surface(gx, gy, z, cmap="viridis", linewidth=0, antialiased=True)
    ax.set_xlabel(x_var)
    ax.set_ylabel(y_var)
    ax.set_zlabel(out)
    return fig
