"""The per-case results table: its columns (case, status, success, inputs, metrics, ...), the
``results.parquet`` / ``results.csv`` file and the digest that says two sweeps' results are equal."""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from mjatt.sweeps.criterion import known_metrics
from mjatt.sweeps.store import unwritable, write_atomic

if TYPE_CHECKING:
    from mjatt.sweeps.spec import SweepSpec


def metric_names(rows: list[dict]) -> list[str]:
    """The metrics the rows have, in the vehicles' documented order (unknown ones last, as first seen)."""
    known = known_metrics()
    seen: list[str] = []
    for r in rows:
        for k in r.get("metrics", {}):
            if k not in seen:
                seen.append(k)
    return sorted(seen, key=lambda k: (known.index(k) if k in known else len(known), seen.index(k)))


def input_names(rows: list[dict]) -> list[str]:
    """The input columns the rows have, as first seen."""
    seen: list[str] = []
    for r in rows:
        for k in r.get("inputs", {}):
            if k not in seen:
                seen.append(k)
    return seen


def as_float(v):
    """A metric as a float: None (not finite, written as null) is NaN."""
    return math.nan if v is None else float(v)


def results_table(spec: SweepSpec, rows: list[dict]) -> tuple[list[str], list[dict]]:
    """The columns and one flat row per case (what results.parquet / results.csv hold)."""
    metrics, inputs = metric_names(rows), input_names(rows)
    cols = ["case", "status", "success", "message"] + inputs + metrics + ["end_time", "wall_time", "overrides"]
    out = []
    for r in rows:
        flat = {"case": r["case"], "status": r["status"], "success": spec.success.success(r["status"], r["metrics"]),
                "message": r["message"]}
        for k in inputs:
            flat[k] = r["inputs"].get(k)
        for k in metrics:
            flat[k] = as_float(r["metrics"].get(k))
        flat["end_time"] = as_float(r.get("end_time"))
        flat["wall_time"] = float(r.get("wall_time") or 0.0)
        flat["overrides"] = json.dumps(r["overrides"])
        out.append(flat)
    return cols, out


def write_results(spec: SweepSpec, out: Path, cols: list[str], table: list[dict], notes: list[str]) -> Path:
    """Write the table as parquet (or CSV when asked or when pyarrow is missing: a note says so); its path."""
    if spec.results == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            notes.append("pyarrow is not installed, so the results are in CSV (results.csv)")
        else:
            path = out / "results.parquet"
            tbl = pa.Table.from_pylist(table) if table else pa.table({c: [] for c in cols})
            tbl = tbl.select(cols) if table else tbl
            tmp = path.with_name(path.name + ".tmp")
            try:
                pq.write_table(tbl, tmp)
                os.replace(tmp, path)
            except OSError as e:
                tmp.unlink(missing_ok=True)
                raise unwritable(path, e) from None
            return path
    import csv
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in table:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    path = out / "results.csv"
    write_atomic(path, buf.getvalue())
    return path


def results_digest(rows: list[dict]) -> str:
    """sha256 over every row without wall_time: equal digests, bit-for-bit equal results."""
    det = [{k: r.get(k) for k in ("case", "status", "message", "inputs", "overrides", "metrics", "end_time")}
           for r in rows]
    return hashlib.sha256(json.dumps(det, sort_keys=True).encode()).hexdigest()
