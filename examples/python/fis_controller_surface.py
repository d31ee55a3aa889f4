"""A fuzzy controller from a MATLAB .fis file: the paper's 49-rule sliding-mode table, read
with its names, explained at one input (which rules fire, the aggregated set, the crisp
output), exported to FCL, and drawn: its terms and its control surface
(fis_controller_surface.png; the README's figure is this one).

    python examples/python/fis_controller_surface.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib

import fvsc.data
from fvsc import fuzzy

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")

engine = fuzzy.Engine.from_fis(fvsc.data.path("fsmc49.fis"), integration="exact")
print(engine)
ex = engine.explain([0.3, -0.1])
print(ex)                                   # the rules that fire, strongest first, and u
fcl = engine.to_fcl()                       # the same system for fuzzylite / jFuzzyLogic
assert (fuzzy.Engine.from_fcl(fcl, integration="exact").evaluate([0.3, -0.1]) == ex.value).all()

fig = plt.figure(figsize=(12, 4))
engine.plot("s", ax=fig.add_subplot(1, 3, 1))
ax = fig.add_subplot(1, 3, 2)
u = ex.outputs["u"]
ax.fill_between(u.universe, u.membership, alpha=0.4, label="aggregated set")
ax.plot(*u.vertices.T, "k.", ms=3, label="exact vertices")
ax.axvline(u.value, color="r", label=f"centroid u = {u.value:.3f}")
ax.set_xlabel("u")
ax.set_title("s = 0.3, ṡ = −0.1")
ax.legend(fontsize="small")
engine.plot_surface("s", "ds", resolution=41, ax=fig.add_subplot(1, 3, 3, projection="3d"))
fig.suptitle("49-rule fuzzy sliding-mode table (Max-Min, exact centroid)")
fig.tight_layout()
fig.savefig(OUT / "fis_controller_surface.png", dpi=120)
