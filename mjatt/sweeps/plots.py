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
            counts, edges = np.histogram(fin, bins=min(30, max(5, int(np.sqrt(fin.size)) + 1)))
            ax.stairs(counts, edges, fill=True, color="tab:blue", alpha=0.8)  # one artist (hist: one per bin)
            for thr in thresholds.get(m, []):
                ax.axvline(thr, color="tab:red", ls="--", lw=1, label="criterion")
            nn = vals.size - fin.size
            ax.set_title(m + (f"  ({nn} not finite)" if nn else ""), fontsize=9)
            ax.set_ylabel("cases")
            ax.locator_params(axis="x", nbins=5)  # a metric's long tick labels would run together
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


#: a panel's size and the figure's margins and gaps [inches]: the layout is fixed (matplotlib's constrained
#: layout took about half of a sweep's 3-4 s of plotting, at the end of every sweep)
PANEL, MARGIN, GAP = (4.2, 3.0), {"left": 0.6, "right": 0.15, "bottom": 0.35, "top": 0.65}, (0.6, 0.55)


def _grid(Figure, n: int):
    """A figure of ``n`` panels, at most three a row, and its axes (flat)."""
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    width, height = PANEL[0] * ncol, PANEL[1] * nrow
    fig = Figure(figsize=(width, height))
    ax_w = (width - MARGIN["left"] - MARGIN["right"] - GAP[0] * (ncol - 1)) / ncol
    ax_h = (height - MARGIN["bottom"] - MARGIN["top"] - GAP[1] * (nrow - 1)) / nrow
    fig.subplots_adjust(left=MARGIN["left"] / width, right=1 - MARGIN["right"] / width,
                        bottom=MARGIN["bottom"] / height, top=1 - MARGIN["top"] / height,
                        wspace=GAP[0] / ax_w, hspace=GAP[1] / ax_h)
    return fig, np.atleast_1d(fig.subplots(nrow, ncol)).ravel()


def _save(fig, unused, title: str, path: Path) -> Path:
    """Hide the ``unused`` panels, title the figure and write it to ``path``."""
    for ax in unused:
        ax.set_visible(False)
    fig.suptitle(title, y=1 - 0.25 / fig.get_figheight())
    fig.savefig(path, dpi=90)
    return path
