"""Report helpers shared by every study: Markdown tables, CSV files, number formatting, figures, the
runs table and the JSON-safe copy of a result.

Each helper exists once here; the studies (one folder per paper) only decide *what* to write.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

__all__ = ["NO_MATPLOTLIB", "FigureSaver", "clean", "csv_number", "csv_plain", "csv_short_floats", "fmt",
           "environment_section", "figures_section", "Lines", "md_table", "ratio", "recording_name", "render", "runs_section", "runs_table", "where_the_files_are", "settling", "write_csv"]

#: the figures note of a report written without matplotlib (an optional dependency: ``.[plots]``)
NO_MATPLOTLIB = ("matplotlib is not installed, so this report has no figures "
                 "(`pip install matplotlib` and run again to get them)")


# ------------------------------------------------------------------ values
def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and not math.isfinite(v))


def fmt(v, nd: int = 4, dash: str = "–") -> str:
    """A number to ``nd`` significant digits; ``dash`` for None / NaN / inf; yes/no for booleans; any
    other non-number as ``str``."""
    if v is None:
        return dash
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(x):
        return dash
    return f"{v:.{nd}g}"


def settling(v) -> str:
    """A settling time [s], or "not settled" when the signal never stayed in its band (NaN / None)."""
    return "not settled" if _missing(v) else f"{v:.4g}"


def ratio(a, b):
    """a / b, or None when either is missing or b is 0 (a comparison cell with nothing to compare)."""
    if a is None or b is None or not np.isfinite(a) or b == 0:
        return None
    return a / b


# ------------------------------------------------------------------ Markdown
def _cell(c) -> str:
    # a literal | inside a cell (max|e_α|, |S_i(0)|) would otherwise split it into two columns
    return str(c).replace("|", "\\|")


def md_table(header, rows) -> str:
    """A GitHub-Markdown table; ``|`` in the header and in cells is escaped."""
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def recording_name(path) -> str:
    """``recordings/<run>.rrd`` relative to the output folder, or "–" when the run wrote none."""
    return Path(path).relative_to(Path(path).parent.parent).as_posix() if path else "–"


def runs_table(runs: dict, scenario_key: str = "scenario") -> str:
    """The closing "Runs" table: id, scenario, overrides, status (with the message), wall time, recording."""
    rows = [[rid, r[scenario_key], " ".join(r["overrides"]) or "–",
             r["status"] + (f": {r['message']}" if r["message"] else ""), f"{r['wall_time']:.2f}",
             recording_name(r["recording"])] for rid, r in runs.items()]
    return md_table(["run", "scenario", "overrides", "status", "wall [s]", "recording"], rows)


def runs_section(runs: dict, record: bool, scenario_key: str = "scenario") -> list[str]:
    """The report's closing "Runs" section: the runs table, and a note when no recordings were written."""
    return (["## Runs\n", runs_table(runs, scenario_key) + "\n"]
            + ([] if record else ["Recordings were not written (record=False).\n"]))


def figures_section(fig_paths, fig_note: str) -> list[str]:
    """The "Figures" section: one image link per figure, or why there are none."""
    if fig_paths:
        return [f"![{p.stem}]({p.name})\n" for p in fig_paths]
    return [f"No figures: {fig_note}.\n"]


def environment_section(env: dict[str, str]) -> list[str]:
    """The report's closing "Environment" section: what the runs ran on (:mod:`mjatt.provenance`), since
    the last digits of the numbers depend on it."""
    from mjatt.provenance import rows

    return ["## Environment\n", "The runs ran on (the last digits of the numbers above depend on it):\n",
            md_table(["what", "value"], rows(env)) + "\n"]


class Lines(list):
    """A report's lines; a section writes one with ``w(text)`` (or several with ``w += [...]``)."""

    def __call__(self, text: str) -> None:
        self.append(text)


def render(sections, facts) -> list[str]:
    """Run each section ``section(w, facts)`` in order and return all the lines they wrote."""
    w = Lines()
    for section in sections:
        section(w, facts)
    return w


def where_the_files_are(result: dict) -> list[str]:
    """The closing lines of a terminal summary: the report, the figures (or why none), the recordings."""
    lines = [f"report: {result['report']}",
             f"figures: {len(result['figures'])} PNG in {result['out_dir']}" if result["figures"]
             else f"figures: none ({result['figures_note']})"]
    if result["recordings"]:
        lines.append(f"recordings: {len(result['recordings'])} .rrd in {Path(result['out_dir']) / 'recordings'}")
    return lines


# ------------------------------------------------------------------ CSV
def csv_number(v) -> str:
    """Every non-string value to 6 significant digits; "" for missing values."""
    if isinstance(v, str):
        return v
    return "" if _missing(v) else f"{v:.6g}"


def csv_plain(v):
    """The value as Python writes it (full precision); "" for missing values."""
    return "" if _missing(v) else v


def csv_short_floats(v):
    """Floats to 6 significant digits, everything else as it is; "" for missing values."""
    if v is None:
        return ""
    if isinstance(v, (float, np.floating)):
        return "" if not math.isfinite(float(v)) else f"{float(v):.6g}"
    return v


def write_csv(path: Path, header, rows, value=csv_number) -> str:
    """Write one CSV (``value`` formats each cell); returns the path as a string for the result's files."""
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([value(v) for v in row])
    return str(path)


# ------------------------------------------------------------------ figures
class FigureSaver:
    """Saves figures into the output folder and remembers their paths, in order."""

    def __init__(self, out: Path, dpi: int = 100):
        self.out, self.dpi, self.paths = Path(out), dpi, []

    def save(self, fig, name: str, tight: bool = False) -> Path:
        if tight:
            fig.tight_layout()
        p = self.out / name
        fig.savefig(p, dpi=self.dpi)
        self.paths.append(p)
        return p


# ------------------------------------------------------------------ JSON
def clean(x):
    """JSON-serialisable copy: numpy → Python, NaN/inf → None, paths → str."""
    if isinstance(x, dict):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, Path):
        return str(x)
    return x
