"""``Comparison.report``: a Markdown report with its figures, each file written atomically."""
from __future__ import annotations

import os
from typing import Any, List

from ._util import atomic_write as _atomic


def fmt(x: Any, digits: int = 3) -> str:
    """A number as the report prints it (4 significant digits by default)."""
    if x is None or x != x:
        return "—"
    return f"{x:.{digits + 1}g}" if abs(x) < 1e4 else f"{x:.0f}"


def summary_markdown(c: Any, table: Any = None, metrics: Any = None) -> str:
    """The summary (or ``table``) as a Markdown table: mean [95 % CI] per metric, per joint."""
    t = c.summary if table is None else table
    metrics = metrics or ["rms_error", "rms_error_settled", "chattering"]
    head = "| controller | variant | joint | " + " | ".join(
        f"{m} (mean [95 % CI])" for m in metrics) + " | feasible | bound-limited |"
    lines = [head, "|" + " --- |" * (5 + len(metrics))]
    for _, r in t.iterrows():
        cells = [f"{fmt(r[f'{m}_mean'])} [{fmt(r[f'{m}_ci_low'])}, {fmt(r[f'{m}_ci_high'])}]" for m in metrics]
        lines.append(f"| {r['controller']} | {r['variant']} | {r['joint']} | " + " | ".join(cells)
                     + f" | {'yes' if r['feasible'] else 'no'} | {'yes' if r['bound_limited'] else 'no'} |")
    return "\n".join(lines)


def paired_markdown(c: Any, a: str, b: str, metric: str = "rms_error", on: str = "held_out") -> str:
    """``c.paired(a, b)`` as a Markdown table."""
    p = c.paired(a, b, metric=metric, on=on)
    lines = [f"| joint | {metric}: {a} − {b} (mean [95 % CI]) | ratio {a}/{b} | Wilcoxon p | pairs |",
             "| --- | --- | --- | --- | --- |"]
    for _, r in p.iterrows():
        lines.append(f"| {r['joint']} | {fmt(r['diff_mean'])} [{fmt(r['diff_ci_low'])}, {fmt(r['diff_ci_high'])}] | "
                     f"{fmt(r['ratio'])} | {fmt(r['wilcoxon_p'], 2)} | {r['pairs']} |")
    return "\n".join(lines)


def write_report(c: Any, directory: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    os.makedirs(directory, exist_ok=True)
    names: List[str] = list(c.spec["controllers"])
    figs: List[str] = []

    fig, ax = plt.subplots(figsize=(7, 4))
    for name in names:
        t = c.convergence[c.convergence["controller"] == name]
        ax.step(t["trial"], t["best"].replace(np.inf, np.nan), where="post", label=name)
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel(f"best feasible {c.objectives[0]} (rad)")
    ax.set_title(f"Convergence, {c.spec['sampler']} sampler, {c.spec['case']}")
    ax.legend()
    fig.tight_layout()
    _atomic(os.path.join(directory, "convergence.png"), lambda p: fig.savefig(p, dpi=90, format="png"))
    plt.close(fig)
    figs.append("convergence.png")

    n = int(c.summary["joint"].max()) + 1
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.6), squeeze=False)
    for j in range(n):
        ax = axes[0][j]
        data, labels = [], []
        for name in names:
            for variant in ("default", "tuned"):
                data.append(c._held[(name, variant)]["rms_error"][:, j])
                labels.append(f"{name}\n{variant}")
        ax.boxplot(data)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
        ax.set_yscale("log")
        ax.set_title(f"joint {j} (0-based)")
        ax.set_ylabel("RMS error (rad)")
    fig.suptitle(f"RMS error on the {len(data[0])} held-out seeds")
    fig.tight_layout()
    _atomic(os.path.join(directory, "held_out.png"), lambda p: fig.savefig(p, dpi=90, format="png"))
    plt.close(fig)
    figs.append("held_out.png")

    if c.fronts:
        o1, o2 = c.objectives[0], c.objectives[1]
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for name, f in c.fronts.items():
            ax.plot(f[f"objective_{o2}"], f[f"objective_{o1}"], "o-", ms=4, label=name)
        if c.budget is not None:
            ax.axvline(float(np.mean(c.budget)), color="grey", ls="--", lw=1, label="budget (mean over joints)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{o2} (mean over joints and seeds)")
        ax.set_ylabel(f"{o1} (mean over joints and seeds)")
        ax.set_title(f"Pareto fronts, {c.spec['case']}")
        ax.legend(fontsize=8)
        fig.tight_layout()
        _atomic(os.path.join(directory, "fronts.png"), lambda p: fig.savefig(p, dpi=90, format="png"))
        plt.close(fig)
        figs.append("fronts.png")

    parts = [f"# Comparison: {', '.join(names)} in `{c.spec['case']}`", "",
             f"{c.spec['trials']} trials per controller ({c.spec['sampler']}), {c.spec['seeds']} tuning seed(s), "
             f"{c.spec['held_out']} held-out seeds; constraints {c.constraints}; budget (chattering per joint, "
             f"N m/s): {[round(b, 1) for b in c.budget] if c.budget else 'none'}; ω_max = {c.omega_max:.1f} rad/s.",
             "", "## Held-out seeds", "", summary_markdown(c), ""]
    if len(names) >= 2:
        parts += ["## Paired differences (tuned)", "", paired_markdown(c, names[1], names[0]), ""]
    if c.robustness is not None:
        parts += ["## Robustness set", "", summary_markdown(c, c.robustness), ""]
    parts += [f"![{f}]({f})" for f in figs]
    text = "\n".join(parts) + "\n"
    path = os.path.join(directory, "report.md")

    def write(p: str) -> None:
        with open(p, "w") as f:
            f.write(text)

    _atomic(path, write)
    return path
