"""The summary's figures (when matplotlib is importable): metric histograms with the criterion's
thresholds, and the success rate over each numeric dispersion."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mjatt.schema import finite_number

if TYPE_CHECKING:
    from mjatt.sweeps.spec import SweepSpec


def write_plots(spec: SweepSpec, out: Path, table: list[dict], metrics: list[str],
                inputs: list[str]) -> tuple[list[Path], str]:
    """Write OUT/plots/*.png; the paths, and a note when matplotlib is missing."""
    if not table:
        return [], ""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], "matplotlib is not installed, so there are no plots (`pip install matplotlib` and run again)"
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    paths = []
    done = [t for t in table if t["status"] == "completed"]
    thresholds: dict[str, list[float]] = {}
    for name, _op, v in spec.success.comparisons():
        if name != "status":
            thresholds.setdefault(name, []).append(v)
    shown = [m for m in metrics if any(math.isfinite(t[m]) for t in done)]
    if shown:
        fig, axes = _grid(Figure, len(shown))
        for ax, m in zip(axes, shown):
            vals = np.array([t[m] for t in done], float)
            fin = vals[np.isfinite(vals)]
            ax.hist(fin, bins=min(30, max(5, int(np.sqrt(fin.size)) + 1)), color="tab:blue", alpha=0.8)
            for thr in thresholds.get(m, []):
                ax.axvline(thr, color="tab:red", ls="--", lw=1, label="criterion")
            nn = vals.size - fin.size
            ax.set_title(m + (f"  ({nn} not finite)" if nn else ""), fontsize=9)
            ax.set_ylabel("cases")
            ax.grid(alpha=0.3)
        paths.append(_save(fig, axes[len(shown):], f"metric histograms, {len(done)} completed cases of {len(table)}",
                           pdir / "metrics_hist.png"))
    cols = [c for c in inputs if c != "seed" and not c.startswith("initial.quat.")
            and all(finite_number(t.get(c)) for t in table)]
    if cols:
        fig, axes = _grid(Figure, len(cols))
        succ = np.array([t["success"] for t in table], float)
        for ax, c in zip(axes, cols):
            x = np.array([t[c] for t in table], float)
            lo, hi = float(x.min()), float(x.max())
            nb = min(10, max(1, len(x) // 5))
            if hi > lo:
                edges = np.linspace(lo, hi, nb + 1)
                k = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, nb - 1)
                rate = np.array([succ[k == b].mean() if np.any(k == b) else np.nan for b in range(nb)])
                ax.bar(0.5 * (edges[1:] + edges[:-1]), rate, width=np.diff(edges) * 0.9, color="tab:green", alpha=0.6)
            ax.scatter(x, succ + (np.arange(len(x)) % 7 - 3) * 0.01, s=6, color="k", alpha=0.5)
            ax.set_ylim(-0.08, 1.08)
            ax.set_title(c, fontsize=9)
            ax.set_ylabel("success rate")
            ax.grid(alpha=0.3)
        paths.append(_save(fig, axes[len(cols):],
                           f"success over the dispersions ({spec.success.text}); bars: rate per bin, dots: cases",
                           pdir / "success_vs_inputs.png"))
    return paths, ""


def _grid(Figure, n: int):
    """A figure of ``n`` panels, at most three a row, and its axes (flat)."""
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig = Figure(figsize=(4.2 * ncol, 3.0 * nrow), layout="constrained")
    return fig, np.atleast_1d(fig.subplots(nrow, ncol)).ravel()


def _save(fig, unused, title: str, path: Path) -> Path:
    """Hide the ``unused`` panels, title the figure and write it to ``path``."""
    for ax in unused:
        ax.set_visible(False)
    fig.suptitle(title)
    fig.savefig(path, dpi=90)
    return path
